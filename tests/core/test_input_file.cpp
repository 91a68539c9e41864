// core/input_file: chunked line reading with bounded memory (line length, input size), FIFOs
// without a writer, and the stop request (core/interrupt) honoured while reading or waiting.
#include "armtrack/core/input_file.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "armtrack/core/error.hpp"
#include "armtrack/core/interrupt.hpp"
#include "armtrack/core/text_file.hpp"
#include "testing.hpp"

namespace armtrack {
namespace {

using namespace std::chrono_literals;

std::vector<std::string> all_lines(const std::filesystem::path& p) {
  InputFile in(p, kMaxTableInputBytes);
  std::vector<std::string> lines;
  std::string line;
  while (in.getline(line)) lines.push_back(line);
  return lines;
}

TEST(InputFile, LinesAcrossChunksAndALastLineWithoutNewline) {
  testing::TempDir dir;
  std::string text;
  for (int i = 0; i < 50000; ++i) text += std::to_string(i) + ",x\n";
  text += "last";
  std::ofstream(dir / "a.csv") << text;
  const auto lines = all_lines(dir / "a.csv");
  ASSERT_EQ(lines.size(), 50001u);
  EXPECT_EQ(lines[0], "0,x");
  EXPECT_EQ(lines[49999], "49999,x");
  EXPECT_EQ(lines.back(), "last");
  EXPECT_TRUE(all_lines(dir / "a.csv").size() == 50001u);
}

TEST(InputFile, EmptyFileHasNoLines) {
  testing::TempDir dir;
  std::ofstream(dir / "e.csv");
  EXPECT_TRUE(all_lines(dir / "e.csv").empty());
}

TEST(InputFile, OverlongLineIsAnErrorNamingTheLine) {
  testing::TempDir dir;
  {
    std::ofstream f(dir / "long.csv");
    f << "t,gx\n";
    f << std::string(kMaxLineBytes + 10, '1') << "\n";
  }
  try {
    all_lines(dir / "long.csv");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("long.csv:2: line longer than 1 MiB"), std::string::npos)
        << e.what();
  }
}

TEST(InputFile, DevZeroStopsAtTheLineLimitInsteadOfGrowing) {
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_THROW(all_lines("/dev/zero"), InputError);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s);
  // A whole-text read of it stops at the text limit.
  EXPECT_THROW(read_text_file("/dev/zero"), InputError);
}

TEST(InputFile, RegularFileOverTheLimitIsRefusedBeforeReading) {
  testing::TempDir dir;
  std::ofstream(dir / "big.json") << std::string(2000, ' ');
  try {
    InputFile in(dir / "big.json", 1000);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("more than the limit of 1000 bytes"), std::string::npos)
        << e.what();
  }
}

TEST(InputFile, DirectoryAndMissingFileAreOneLineErrors) {
  testing::TempDir dir;
  EXPECT_THROW(InputFile(dir.path(), 100), InputError);
  EXPECT_THROW(InputFile(dir / "missing.csv", 100), InputError);
}

TEST(InputFile, FifoIsReadOnceItsWriterComes) {
  testing::TempDir dir;
  const auto fifo = dir / "f";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::thread writer([&] {
    std::this_thread::sleep_for(300ms);
    std::ofstream(fifo) << "a\nb\n";
  });
  const auto lines = all_lines(fifo);
  writer.join();
  EXPECT_EQ(lines, (std::vector<std::string>{"a", "b"}));
}

TEST(InputFile, FifoWithoutWriterHonoursTheStopRequest) {
  testing::TempDir dir;
  const auto fifo = dir / "f";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  clear_interrupt();
  std::thread stopper([] {
    std::this_thread::sleep_for(300ms);
    request_interrupt();
  });
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_THROW(all_lines(fifo), Interrupted);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 2s);
  stopper.join();
  clear_interrupt();
}

TEST(InputFile, StopRequestEndsTheReadingOfAnEndlessStream) {
  clear_interrupt();
  std::thread stopper([] {
    std::this_thread::sleep_for(200ms);
    request_interrupt();
  });
  // /dev/zero through read(): data never ends; the flag is checked between chunks.
  InputFile in("/dev/zero", ~std::uint64_t{0});
  char buf[4096];
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_THROW(
      {
        while (in.read(buf) > 0) {
        }
      },
      Interrupted);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 2s);
  stopper.join();
  clear_interrupt();
}

}  // namespace
}  // namespace armtrack
