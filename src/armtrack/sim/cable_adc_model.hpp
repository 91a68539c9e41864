// The dsPIC's 12-bit ADC reading the CS109AV: magnet position (mm) → counts 0..4095.
// See docs/simulation.md, 'Device models'.
#pragma once

#include <cstdint>
#include <functional>

namespace armtrack::sim {

class CableAdcModel {
 public:
  using Characteristic = std::function<double(double magnet_mm)>;  ///< mm → counts (real)
  CableAdcModel();
  explicit CableAdcModel(Characteristic characteristic);
  std::uint16_t convert(double magnet_mm) const;

 private:
  Characteristic characteristic_;
};

}  // namespace armtrack::sim
