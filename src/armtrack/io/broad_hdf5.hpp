// Reader for the BROAD benchmark's trial files (Laidig et al., Data 6(7), 2021, CC BY 4.0); SI
// units. See docs/orientation.md, 'Command line' (BROAD trial files).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "armtrack/core/rotation.hpp"
#include "armtrack/io/imu_csv.hpp"

namespace armtrack::io {

struct BroadTrial {
  std::string name;  ///< file stem
  double rate_hz = 0;
  std::vector<Vec3> gyr;       ///< rad/s
  std::vector<Vec3> acc;       ///< m/s², specific force
  std::vector<Vec3> mag;       ///< µT
  std::vector<Quat> opt_quat;  ///< IMU → ENU reference; NaN where the markers were lost
  std::vector<Vec3> opt_pos;   ///< m (empty when the file has none)
  std::vector<bool> movement;  ///< samples that are scored
  std::size_t size() const { return gyr.size(); }
};

/// Reads a BROAD trial. Throws InputError naming the file and the missing/malformed dataset, or the
/// row of a non-finite IMU value.
BroadTrial read_broad_hdf5(const std::filesystem::path& path);

/// True if the file starts with the HDF5 signature.
bool is_hdf5(const std::filesystem::path& path);

/// The IMU part of a trial as an IMU recording (t = i / rate).
ImuRecording broad_to_imu(const BroadTrial& trial);

}  // namespace armtrack::io
