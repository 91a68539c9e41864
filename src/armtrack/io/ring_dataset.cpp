#include "armtrack/io/ring_dataset.hpp"

#include <algorithm>
#include <fstream>

#include "armtrack/core/error.hpp"
#include "armtrack/core/sample.hpp"
#include "armtrack/io/csv.hpp"

namespace armtrack::io {
namespace {

/// The rate of the dataset's first comment line, `# sampling frequency: N`.
double sampling_frequency(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string() + ": cannot be read");
  std::string line;
  std::getline(in, line);
  const std::string key = "sampling frequency:";
  const auto pos = line.find(key);
  if (line.empty() || line[0] != '#' || pos == std::string::npos)
    throw InputError(path.string() + ":1: expected '# sampling frequency: N'");
  double rate = 0;
  try {
    rate = std::stod(line.substr(pos + key.size()));
  } catch (const std::exception&) {
    rate = 0;
  }
  if (!(rate > 0)) throw InputError(path.string() + ":1: the sampling frequency must be > 0");
  return rate;
}

std::string seg_prefix(int k) {
  return "seg" + std::to_string(k + 1) + "_";
}

RingImuStream read_imu(const std::filesystem::path& path) {
  RingImuStream s;
  s.rate_hz = sampling_frequency(path);
  const CsvTable t = read_csv(path);
  s.gyr.resize(kRingSegments);
  s.acc.resize(kRingSegments);
  for (int k = 0; k < kRingSegments; ++k) {
    std::size_t g[3], a[3];
    for (int i = 0; i < 3; ++i) {
      const std::string ax(1, static_cast<char>('x' + i));
      g[i] = t.index(seg_prefix(k) + "gyr_" + ax);
      a[i] = t.index(seg_prefix(k) + "acc_" + ax);
    }
    for (std::size_t r = 0; r < t.rows(); ++r) {
      const Vec3 gy(t.at(r, g[0]), t.at(r, g[1]), t.at(r, g[2]));
      const Vec3 ac(t.at(r, a[0]), t.at(r, a[1]), t.at(r, a[2]));
      if (!gy.allFinite() || !ac.allFinite())
        throw InputError(path.string() + ":" + std::to_string(t.line_of_row[r]) + ": " +
                         seg_prefix(k) + "gyr/acc not finite");
      s.gyr[k].push_back(gy);
      s.acc[k].push_back(ac);
    }
  }
  if (s.size() < 2) throw InputError(path.string() + ": needs at least two samples");
  return s;
}

}  // namespace

RingTrial read_ring_trial(const std::filesystem::path& dir) {
  if (!std::filesystem::is_directory(dir)) throw InputError(dir.string() + ": not a folder");
  RingTrial trial;
  trial.name = dir.filename().string();
  if (trial.name.empty()) trial.name = dir.parent_path().filename().string();
  trial.rigid = read_imu(dir / "imu_rigid.csv");
  trial.nonrigid = read_imu(dir / "imu_nonrigid.csv");
  if (trial.rigid.size() != trial.nonrigid.size() || trial.rigid.rate_hz != trial.nonrigid.rate_hz)
    throw InputError(dir.string() +
                     ": imu_rigid.csv and imu_nonrigid.csv differ in length or rate");
  const std::filesystem::path omc = dir / "omc.csv";
  trial.omc_rate_hz = sampling_frequency(omc);
  const CsvTable t = read_csv(omc);
  trial.omc_quat.resize(kRingSegments);
  for (int k = 0; k < kRingSegments; ++k) {
    const std::size_t w = t.index(seg_prefix(k) + "quat_w"), x = t.index(seg_prefix(k) + "quat_x"),
                      y = t.index(seg_prefix(k) + "quat_y"), z = t.index(seg_prefix(k) + "quat_z");
    for (std::size_t r = 0; r < t.rows(); ++r) {
      Quat q(t.at(r, w), t.at(r, x), t.at(r, y), t.at(r, z));
      if (q.coeffs().allFinite() && q.norm() > 0.5)
        q.normalize();
      else
        q = Quat(kNaN, kNaN, kNaN, kNaN);
      trial.omc_quat[k].push_back(q);
    }
  }
  if (t.rows() < 2) throw InputError(omc.string() + ": needs at least two frames");
  return trial;
}

std::vector<std::filesystem::path> ring_trial_dirs(const std::filesystem::path& dir) {
  if (!std::filesystem::is_directory(dir))
    throw InputError(dir.string() + ": not a folder (expected the RING dataset's folder)");
  std::vector<std::filesystem::path> out;
  if (std::filesystem::exists(dir / "omc.csv")) out.push_back(dir);
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.is_directory() && std::filesystem::exists(e.path() / "omc.csv")) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  if (out.empty())
    throw InputError(dir.string() +
                     ": no trial folders (sub-folders with omc.csv, imu_rigid.csv, "
                     "imu_nonrigid.csv)");
  return out;
}

}  // namespace armtrack::io
