// One trial of the RING validation dataset (Bachhuber et al.): a five-segment chain with IMUs
// strapped rigidly and non-rigidly (imu_rigid.csv, imu_nonrigid.csv; rad/s, m/s², sensor frames)
// and optical segment orientations (omc.csv; segment → optical world). Both streams start at t = 0.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "armtrack/core/rotation.hpp"

namespace armtrack::io {

/// Number of segments of the dataset's chain (seg1 … seg5).
inline constexpr int kRingSegments = 5;

struct RingImuStream {
  double rate_hz = 0;
  /// Per segment (index 0 = seg1), one entry per sample.
  std::vector<std::vector<Vec3>> gyr, acc;
  std::size_t size() const { return gyr.empty() ? 0 : gyr[0].size(); }
};

struct RingTrial {
  std::string name;  ///< the trial folder's name
  RingImuStream rigid, nonrigid;
  double omc_rate_hz = 0;
  /// Per segment, one per optical frame; NaN components where the segment was not seen.
  std::vector<std::vector<Quat>> omc_quat;
};

/// Reads a trial folder. Throws InputError naming the file for a missing file, a missing column,
/// a missing or bad `# sampling frequency:` line, or streams of mismatched length.
RingTrial read_ring_trial(const std::filesystem::path& dir);

/// The trial folders of a dataset folder (sub-folders holding omc.csv), sorted by name. Throws
/// InputError when `dir` is missing or holds none.
std::vector<std::filesystem::path> ring_trial_dirs(const std::filesystem::path& dir);

}  // namespace armtrack::io
