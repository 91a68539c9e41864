// live::StaticFiles: the viewer's files under /, the two vendor folders, MIME types, and no file
// outside those roots (symlinks resolved).
#include <gtest/gtest.h>

#include <fstream>

#include "armtrack/live/static_files.hpp"
#include "testing.hpp"

namespace armtrack::live {
namespace {

TEST(StaticFiles, ServesTheWebRootAndTheVendorFolders) {
  testing::TempDir dir;
  std::filesystem::create_directories(dir.path() / "web");
  std::ofstream(dir.path() / "web" / "index.html") << "<title>viewer</title>";
  const StaticFiles files(dir.path() / "web", testing::source_dir() / "node_modules");
  const auto index = files.find("/");
  ASSERT_TRUE(index);
  EXPECT_EQ(index->body, "<title>viewer</title>");
  EXPECT_EQ(index->content_type, "text/html; charset=utf-8");
  const auto three = files.find("/vendor/three/build/three.module.js");
  ASSERT_TRUE(three);
  EXPECT_EQ(three->content_type, "text/javascript; charset=utf-8");
  EXPECT_FALSE(files.resolve("/vendor/uplot/uPlot.esm.js").empty());
  EXPECT_FALSE(files.find("/missing.js"));
}

TEST(StaticFiles, NeverLeavesItsRoots) {
  testing::TempDir dir;
  std::filesystem::create_directories(dir.path() / "web");
  std::ofstream(dir.path() / "secret.txt") << "outside";
  std::filesystem::create_symlink(dir.path() / "secret.txt", dir.path() / "web" / "link.txt");
  std::filesystem::create_directories(dir.path() / "web" / "sub");
  const StaticFiles files(dir.path() / "web", dir.path() / "no-node-modules");
  EXPECT_TRUE(files.resolve("/link.txt").empty());
  EXPECT_TRUE(files.resolve("/sub").empty()) << "a folder is not a file";
  EXPECT_TRUE(files.resolve("/vendor/three/build/three.module.js").empty());
}

TEST(StaticFiles, MimeTypeByExtension) {
  EXPECT_EQ(mime_type("a.css"), "text/css; charset=utf-8");
  EXPECT_EQ(mime_type("a.mjs"), "text/javascript; charset=utf-8");
  EXPECT_EQ(mime_type("a.map"), "application/json");
  EXPECT_EQ(mime_type("a.svg"), "image/svg+xml");
  EXPECT_EQ(mime_type("a.bin"), "application/octet-stream");
}

}  // namespace
}  // namespace armtrack::live
