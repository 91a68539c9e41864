// One IMU's recording (IMU CSV or BROAD .hdf5) run through an orientation estimator of
// fusion/batch.hpp, writing the orientation CSV `t,qw,qx,qy,qz` (q rotates sensor -> earth).
// `armtrack orient` is this function.
#pragma once

#include <cstddef>
#include <functional>
#include <string>

#include "armtrack/fusion/batch.hpp"

namespace armtrack::offline {

struct OrientRecordingRun {
  std::string input;               ///< IMU CSV or BROAD .hdf5
  std::string output;              ///< orientation CSV to write
  std::string filter = "armtrack";  ///< a name of fusion::estimator_names()
  bool use_mag = true;             ///< false ignores a magnetometer in the recording
  /// Sensor white noise for rest detection: a noise-params JSON (`armtrack allan --imu
  /// --params`), "auto" (read off the recording's still stretches) or "none" (the defaults).
  std::string noise = "auto";
  std::string calibration;  ///< calibration JSON applied to every sample first ("": none)
};

struct OrientRecordingResult {
  bool completed = false;         ///< false: interrupted, nothing written
  std::size_t orientations = 0;   ///< rows written
  std::size_t saturated = 0;      ///< samples with the gyro at its range
};

struct OrientRecordingHooks {
  /// One line of information or a warning (no newline), in order.
  std::function<void(const std::string&)> message;
  /// Percentage of the estimation done, called when it changes.
  std::function<void(int percent)> progress;
  /// Called once when the estimator has run (after the last progress call, before any warning).
  std::function<void()> progress_end;
  /// Polled before every row written; true stops the run (completed = false, nothing written).
  std::function<bool()> interrupted;
};

/// The white noise `how` (OrientRecordingRun::noise) gives for a series, largest axis (rest
/// detection must not mistake the noisiest axis for motion); fields left at their defaults for
/// "none". Throws InputError for an unreadable noise file.
fusion::SensorNoise sensor_noise(const std::string& how, const fusion::ImuSeries& series);

/// Throws UsageError for an unknown filter, InputError for an unreadable input, calibration or
/// noise file, fewer than two samples, a non-finite magnetometer value (with use_mag) or an
/// output that cannot be written.
OrientRecordingResult orient_recording(const OrientRecordingRun& run,
                                       const OrientRecordingHooks& hooks = {});

}  // namespace armtrack::offline
