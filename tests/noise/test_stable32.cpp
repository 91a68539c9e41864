// Exactness against Stable32 1.60 on PHASE.DAT (the reference runs in tests/data/allan).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "armtrack/noise/allan.hpp"
#include "testing.hpp"

namespace {

using namespace armtrack::noise;

struct RefRow {
  std::size_t m, n;
  double tau;
  int alpha;
  double lo, dev, hi;
};

std::vector<double> read_numbers(const std::string& path) {
  std::ifstream in(path);
  std::vector<double> v;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    v.push_back(std::stod(line));
  }
  return v;
}

std::vector<RefRow> read_reference(const std::string& path) {
  std::ifstream in(path);
  std::vector<RefRow> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    RefRow r{};
    ss >> r.m >> r.tau >> r.n >> r.alpha >> r.lo >> r.dev >> r.hi;
    rows.push_back(r);
  }
  return rows;
}

class PhaseDat : public ::testing::TestWithParam<const char*> {};

TEST_P(PhaseDat, MatchesStable32Octave) {
  const std::string dir = (armtrack::testing::test_data() / "allan").string() + "/";
  const std::vector<double> x = read_numbers(dir + "PHASE.DAT");
  ASSERT_EQ(x.size(), 1001u);
  const std::string name = GetParam();
  const auto dev = parse_dev_type(name);
  ASSERT_TRUE(dev);
  const auto ref = read_reference(dir + "phase_dat_" + name + "_octave.txt");
  ASSERT_FALSE(ref.empty());
  AllanOptions opt;
  opt.dev = *dev;
  opt.data = DataType::phase;
  opt.rate_hz = 1.0;
  const auto afs = octave_factors(max_averaging_factor(*dev, x.size()));
  const auto res = analyse(x, opt, afs);
  ASSERT_EQ(res.size(), ref.size()) << "octave set differs from Stable32's";
  for (std::size_t i = 0; i < ref.size(); ++i) {
    SCOPED_TRACE("m=" + std::to_string(ref[i].m));
    EXPECT_EQ(res[i].m, ref[i].m);
    EXPECT_EQ(res[i].n, ref[i].n);
    EXPECT_EQ(res[i].alpha, ref[i].alpha);
    EXPECT_NEAR(res[i].dev / ref[i].dev - 1.0, 0.0, 2e-3);
    EXPECT_NEAR(res[i].dev_lo / ref[i].lo - 1.0, 0.0, 1e-2);
    EXPECT_NEAR(res[i].dev_hi / ref[i].hi - 1.0, 0.0, 1e-2);
    std::printf("%s m=%zu dev %.4e/%.4e lo %.4e/%.4e hi %.4e/%.4e edf %.2f\n", name.c_str(),
                res[i].m, res[i].dev, ref[i].dev, res[i].dev_lo, ref[i].lo, res[i].dev_hi,
                ref[i].hi, res[i].edf);
  }
}

INSTANTIATE_TEST_SUITE_P(AllTypes, PhaseDat,
                         ::testing::Values("adev", "oadev", "mdev", "hdev", "ohdev", "tdev",
                                           "totdev"));

}  // namespace
