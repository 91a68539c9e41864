// The default sample rate (core) and the device's default sample period (protocol) are one.
#include <gtest/gtest.h>

#include <cmath>

#include "armtrack/core/sample.hpp"
#include "armtrack/protocol/device_codec.hpp"

namespace armtrack {
namespace {

TEST(DefaultRate, IsTheDefaultSamplePeriodOfTheDevice) {
  EXPECT_EQ(std::lround(1e6 / kDefaultRateHz), long(protocol::kDefaultSamplePeriodUs));
}

}  // namespace
}  // namespace armtrack
