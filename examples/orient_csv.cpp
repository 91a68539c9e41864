// Orientation of every sample of an IMU CSV with armtrack's online filter; prints t,qw,qx,qy,qz.
// Usage: orient_csv rec.csv [filter]      (filters: armtrack, vqf, madgwick, mahony, baseline)
#include <cstdio>
#include <exception>
#include <string>

#include "armtrack/fusion/orientation_filter.hpp"
#include "armtrack/io/imu_csv.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s rec.csv [filter]\n", argv[0]);
    return 2;
  }
  try {
    const auto rec = armtrack::io::read_imu_csv(argv[1]);  // SI units, sensor frame
    auto filter = armtrack::fusion::make_filter(argc > 2 ? argv[2] : "armtrack", rec.rate_hz);
    std::printf("t,qw,qx,qy,qz\n");
    for (const auto& s : rec.samples) {
      filter->update(s.gyr, s.acc, rec.has_mag ? &s.mag : nullptr);
      const auto q = filter->quat();  // sensor -> earth (ENU), Hamilton w,x,y,z
      std::printf("%.4f,%.6f,%.6f,%.6f,%.6f\n", s.t, q.w(), q.x(), q.y(), q.z());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "orient_csv: %s\n", e.what());
    return 1;
  }
  return 0;
}
