#include "armtrack/core/physical_ranges.hpp"

#include <cmath>
#include <cstdio>

#include "armtrack/core/error.hpp"

namespace armtrack::ranges {
namespace {

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

bool in_range(double v, const Range& r) { return std::isfinite(v) && v >= r.lo && v <= r.hi; }

std::string range_text(const Range& r) {
  std::string s = "[" + number_text(r.lo) + ", " + number_text(r.hi) + "]";
  if (r.unit[0] != '\0') s += std::string(" ") + r.unit;
  return s;
}

void check(double v, const Range& r, const std::string& where, const std::string& name) {
  if (in_range(v, r)) return;
  throw InputError(where + ": " + name + " = " + number_text(v) +
                   " is outside the accepted range " + range_text(r));
}

void check(const Eigen::Vector3d& v, const Range& r, const std::string& where,
           const std::string& name) {
  for (int i = 0; i < 3; ++i) check(v[i], r, where, name + "[" + std::to_string(i) + "]");
}

}  // namespace armtrack::ranges
