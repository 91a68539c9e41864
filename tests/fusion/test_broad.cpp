// BROAD regression (Laidig et al., "BROAD — A Benchmark for Robust Inertial Orientation
// Estimation", Data 6(7), 2021, CC BY 4.0): the reader, its errors, and accuracy on one trial.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <vector>

#include "armtrack/core/error.hpp"
#include "armtrack/core/units.hpp"
#include "armtrack/fusion/batch.hpp"
#include "armtrack/fusion/scoring.hpp"
#include "armtrack/io/broad_hdf5.hpp"
#include "testing.hpp"

namespace armtrack::fusion {
namespace {

using units::rad_to_deg;

std::filesystem::path trial_path() {
  return testing::test_data() / "broad" / "02_undisturbed_slow_rotation_B.hdf5";
}

TEST(Broad, ReadsTrial) {
  ASSERT_TRUE(std::filesystem::exists(trial_path())) << trial_path();
  const auto t = io::read_broad_hdf5(trial_path());
  EXPECT_NEAR(t.rate_hz, 285.714, 0.01);
  ASSERT_GT(t.size(), 10000u);
  EXPECT_EQ(t.acc.size(), t.size());
  EXPECT_EQ(t.mag.size(), t.size());
  EXPECT_EQ(t.opt_quat.size(), t.size());
  EXPECT_EQ(t.movement.size(), t.size());
  // At rest at the start: specific force ≈ +g.
  EXPECT_NEAR(t.acc[0].norm(), 9.81, 0.3);
}

TEST(Broad, AccuracyBeatsThresholdsOnOneTrial) {
  ASSERT_TRUE(std::filesystem::exists(trial_path())) << trial_path();
  const auto t = io::read_broad_hdf5(trial_path());
  const ImuSeries s{t.rate_hz, t.gyr, t.acc, t.mag, {}};
  auto rmse = [&](const std::string& name, bool nine) {
    return rad_to_deg(
        broad_rmse(estimate(name, s, nine).quat, t.opt_quat, t.movement, !nine).total);
  };
  // Our VQF implementation reproduces the published algorithm (0.63° 6-D on this trial).
  EXPECT_NEAR(rmse("vqf", false), 0.63, 0.05);
  // armtrack: 0.55° 6-D / 1.17° 9-D (VQF 1.37°); offline 0.44° / 0.56° when these thresholds
  // were set. Online 9-D got worse on this undisturbed trial with the adaptive heading correction
  // (0.86° with the fixed τ_mag = 30 s, which suits it; see docs/orientation.md), the mean over
  // the seven trials better.
  EXPECT_LT(rmse("armtrack", false), 0.60);
  EXPECT_LT(rmse("armtrack", true), 1.25);
  EXPECT_LT(rmse("armtrack", true), rmse("vqf", true));
  EXPECT_LT(rmse("armtrack-offline", false), 0.50);
  EXPECT_LT(rmse("armtrack-offline", true), 0.65);
  // The gyro-only thesis baseline drifts.
  EXPECT_GT(rmse("baseline", false), 2.0);
}

// The seven trials of the orientation benchmark (bench/README.md), when scripts/fetch-data has
// fetched them: the means stay below the targets and below our VQF.
TEST(BroadFetched, MeansOfTheSevenTrialsBeatTargetsAndVqf) {
  const auto dir = testing::fetched_data() / "broad";
  std::vector<std::filesystem::path> files;
  if (std::filesystem::is_directory(dir))
    for (const auto& e : std::filesystem::directory_iterator(dir))
      if (e.path().extension() == ".hdf5") files.push_back(e.path());
  if (files.size() < 7)
    GTEST_SKIP() << "needs the 7 BROAD benchmark trials in " << dir
                 << ": run scripts/fetch-data (found " << files.size() << ")";
  double sum[2][2] = {};  // [armtrack, vqf][6-D, 9-D]
  for (const auto& f : files) {
    const auto t = io::read_broad_hdf5(f);
    const ImuSeries s{t.rate_hz, t.gyr, t.acc, t.mag, {}};
    for (int nine = 0; nine < 2; ++nine) {
      sum[0][nine] += broad_rmse(estimate("armtrack", s, nine).quat, t.opt_quat, t.movement, !nine).total;
      sum[1][nine] += broad_rmse(estimate("vqf", s, nine).quat, t.opt_quat, t.movement, !nine).total;
    }
  }
  const double n = static_cast<double>(files.size());
  EXPECT_LT(rad_to_deg(sum[0][0] / n), 1.52);
  EXPECT_LT(rad_to_deg(sum[0][1] / n), 1.91);
  EXPECT_LT(sum[0][0], sum[1][0]);
  EXPECT_LT(sum[0][1], sum[1][1]);
}

/// Writes a small BROAD-like file with libhdf5.
void write_file(const std::filesystem::path& path, std::size_t n, bool with_acc,
                std::size_t nan_row) {
  const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  const hsize_t one = 1;
  const hid_t scalar = H5Screate_simple(1, &one, nullptr);
  const hid_t attr =
      H5Acreate2(f, "sampling_rate", H5T_NATIVE_DOUBLE, scalar, H5P_DEFAULT, H5P_DEFAULT);
  const double rate = 100.0;
  H5Awrite(attr, H5T_NATIVE_DOUBLE, &rate);
  H5Aclose(attr);
  H5Sclose(scalar);
  auto put = [&](const char* name, std::vector<double> v) {
    const hsize_t dims[2] = {n, 3};
    const hid_t sp = H5Screate_simple(2, dims, nullptr);
    const hid_t ds = H5Dcreate2(f, name, H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Dclose(ds);
    H5Sclose(sp);
  };
  std::vector<double> gyr(3 * n, 0.0), acc(3 * n, 0.0);
  for (std::size_t i = 0; i < n; ++i) acc[3 * i + 2] = 9.81;
  if (nan_row < n) gyr[3 * nan_row + 1] = std::nan("");
  put("imu_gyr", gyr);
  if (with_acc) put("imu_acc", acc);
  H5Fclose(f);
}

TEST(Broad, MissingDatasetIsNamed) {
  testing::TempDir dir;
  write_file(dir / "a.hdf5", 10, false, 99);
  try {
    io::read_broad_hdf5(dir / "a.hdf5");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing dataset 'imu_acc'"), std::string::npos)
        << e.what();
  }
}

TEST(Broad, NonFiniteSampleIsRejectedNamingTheRow) {
  testing::TempDir dir;
  write_file(dir / "b.hdf5", 10, true, 7);
  try {
    io::read_broad_hdf5(dir / "b.hdf5");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'imu_gyr' row 7"), std::string::npos) << e.what();
  }
  write_file(dir / "c.hdf5", 10, true, 99);
  const auto t = io::read_broad_hdf5(dir / "c.hdf5");
  EXPECT_EQ(t.size(), 10u);
  EXPECT_TRUE(t.mag.empty());
  EXPECT_TRUE(io::is_hdf5(dir / "c.hdf5"));
}

TEST(Broad, NotHdf5IsOneLineError) {
  testing::TempDir dir;
  { std::ofstream(dir / "x.hdf5") << "t,gx\n"; }
  EXPECT_FALSE(io::is_hdf5(dir / "x.hdf5"));
  EXPECT_THROW(io::read_broad_hdf5(dir / "x.hdf5"), InputError);
  EXPECT_THROW(io::read_broad_hdf5(dir / "missing.hdf5"), InputError);
}

}  // namespace
}  // namespace armtrack::fusion
