// armtrack's orientation filter: VQF (vqf.hpp) with armtrack's extensions on, one parameter set
// for all recordings (docs/orientation.md), and the adaptation of VQF's rest detection to a
// sensor's white noise.
#pragma once

#include "armtrack/fusion/orientation_filter.hpp"
#include "armtrack/fusion/vqf.hpp"

namespace armtrack::fusion {

/// armtrack's parameter set (filter name "armtrack").
VqfParams armtrack_params();

/// Adapts the rest-detection thresholds to a sensor's white noise: the deviation from the
/// low-passed signal of a still sensor is ≈ √3·σ (σ = density·√rate per axis); the thresholds are
/// raised to 3× that where the defaults (set for BROAD's IMU) would never see rest.
VqfParams with_sensor_noise(VqfParams p, const SensorNoise& noise, double rate_hz);

}  // namespace armtrack::fusion
