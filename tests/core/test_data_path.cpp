#include "armtrack/core/data_path.hpp"

#include <gtest/gtest.h>

#include "testing.hpp"

namespace armtrack {
namespace {

// This test runs from the build tree, so its data comes from the source tree. The installed
// case (share/armtrack beside bin/) is tests/integration/install_test.sh.
TEST(DataPath, BuildTreeExecutableUsesTheSourceTree) {
  const auto exe_dir = executable_dir();
  ASSERT_FALSE(exe_dir.empty());
  EXPECT_TRUE(std::filesystem::exists(exe_dir)) << exe_dir;
  EXPECT_EQ(std::filesystem::weakly_canonical(data_path("web")),
            std::filesystem::weakly_canonical(testing::source_dir() / "web"));
  EXPECT_TRUE(std::filesystem::exists(data_path("web") / "index.html"));
  EXPECT_EQ(std::filesystem::weakly_canonical(data_path("node_modules/uplot/dist")),
            std::filesystem::weakly_canonical(testing::source_dir() / "node_modules/uplot/dist"));
}

}  // namespace
}  // namespace armtrack
