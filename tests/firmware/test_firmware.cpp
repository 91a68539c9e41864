// The firmware core over a fake HAL: the serial menu, the sampler's timing and counter, and
// the proof that it never touches the heap and cannot throw.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <new>
#include <string>
#include <vector>

#include "armtrack/firmware/adis16350_regs.hpp"
#include "armtrack/firmware/firmware.hpp"
#include "armtrack/protocol/decoder.hpp"
#include "testing.hpp"

// GCC 12 flags malloc/free inside replaced operator new/delete as mismatched: they are not.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
// Every allocation of this test program is counted, so a firmware path that allocates shows.
namespace {
std::atomic<long> g_allocations{0};
}
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  return operator new(n);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

using namespace armtrack;
namespace regs = armtrack::firmware::adis16350;

namespace {

// A minimal ADIS16350 stand-in: fixed outputs, one-frame read pipeline, empty chip selects
// reading all ones.
struct FakeHal final : firmware::Spi, firmware::Uart, firmware::Adc, firmware::Tick {
  std::uint16_t transfer(std::uint8_t cs, std::uint16_t mosi) override {
    std::uint16_t out = 0;
    if (pending[cs] == regs::kZAcclOut)
      out = regs::kNewData | (static_cast<std::uint16_t>(-397) & 0x3FFF);
    if (pending[cs] == regs::kXGyroOut) out = regs::kNewData | 1365;
    pending[cs] = (mosi & 0x8000) ? 0xFF : (mosi >> 8) & 0x3F;
    return cs < imus ? out : regs::kNoDevice;
  }
  std::size_t write(const std::uint8_t* d, std::size_t n) override {
    tx.insert(tx.end(), d, d + n);
    return n;
  }
  std::size_t writable() override { return 4096; }
  int read() override {
    if (rx.empty()) return -1;
    const int c = rx.front();
    rx.pop_front();
    return c;
  }
  std::uint16_t convert(std::uint8_t) override { return 1234; }
  std::uint64_t now_us() override { return now; }

  void type(const std::string& s) { rx.insert(rx.end(), s.begin(), s.end()); }
  std::string text() {
    std::string s(tx.begin(), tx.end());
    tx.clear();
    return s;
  }
  std::array<std::uint16_t, 4> pending{0xFF, 0xFF, 0xFF, 0xFF};
  int imus = 1;
  std::vector<std::uint8_t> tx;
  std::deque<std::uint8_t> rx;
  std::uint64_t now = 0;
};

struct Board {
  FakeHal hal;
  firmware::Firmware fw{firmware::Hal{hal, hal, hal, hal}};
  Board() { fw.init(); }
  std::string command(const std::string& line) {
    hal.text();
    hal.type(line + "\r");
    fw.poll();
    return hal.text();
  }
};

}  // namespace

TEST(Firmware, BannerAndMenuShowTheThesisDefaults) {
  Board b;
  const std::string menu = b.command("");
  EXPECT_NE(menu.find("96.34 Hz (10380 us)"), std::string::npos) << menu;
  EXPECT_NE(menu.find("300 deg/s"), std::string::npos);
  EXPECT_NE(menu.find("start | stop | status"), std::string::npos);
}

TEST(Firmware, CommandsAnswerOkOrErr) {
  Board b;
  EXPECT_NE(b.command("rate 100").find("OK period_us=10000 rate_hz=100.00"), std::string::npos);
  EXPECT_NE(b.command("period 10380").find("OK period_us=10380 rate_hz=96.34"), std::string::npos);
  EXPECT_NE(b.command("rate 5000").find("ERR rate"), std::string::npos);
  EXPECT_NE(b.command("range 150").find("OK range=150"), std::string::npos);
  EXPECT_NE(b.command("range 100").find("ERR range"), std::string::npos);
  EXPECT_NE(b.command("mode binary").find("OK mode=binary"), std::string::npos);
  EXPECT_NE(b.command("format thesis").find("OK format=thesis"), std::string::npos);
  EXPECT_NE(b.command("format xml").find("ERR format"), std::string::npos);
  const std::string imus = b.command("imus 2");
  EXPECT_NE(imus.find("ERR no ADIS16350 answers on chip select 1"), std::string::npos) << imus;
  b.hal.imus = 2;
  EXPECT_NE(b.command("imus 2").find("OK imus=2"), std::string::npos);
  EXPECT_NE(b.command("frobnicate").find("ERR unknown command"), std::string::npos);
  EXPECT_NE(b.command("status").find("OK status fw=1.0 period_us=10380 range=150 filter=1 "
                                     "format=thesis mode=binary imus=2 streaming=0"),
            std::string::npos);
  // Backspace edits the line; '$' of an RN-41 escape never reaches the parser.
  EXPECT_NE(b.command("$$$stat\x7Ftus").find("OK status"), std::string::npos);
}

TEST(Firmware, StreamsOneFramePerPeriodWithTheCounter) {
  Board b;
  b.command("mode binary");
  b.command("start");
  b.hal.text();
  for (b.hal.now = 0; b.hal.now < 1'000'000; b.hal.now += 1000) b.fw.poll();  // 1 s
  protocol::Decoder d({protocol::Format::kArmtrack, protocol::Encoding::kBinary});
  std::vector<protocol::RawFrame> frames;
  d.feed(b.hal.tx, frames);
  // Samples at k·10380 µs; k = 0 was due while the commands were typed (not streaming yet),
  // so k = 1..96 are sent (96·10380 = 996 480 < 10^6).
  ASSERT_EQ(frames.size(), 96u);
  EXPECT_EQ(frames.front().counter, 1u);
  EXPECT_EQ(frames.back().counter, 96u);
  EXPECT_EQ(frames[5].accel[2], -397);
  EXPECT_EQ(frames[5].gyro[0], 1365);
  EXPECT_EQ(frames[5].cable_adc, 1234);
  EXPECT_EQ(d.stats().bytes_skipped, 0u);
  EXPECT_EQ(b.fw.next_wakeup_us(), 97u * 10380u);
}

TEST(Firmware, NeverAllocates) {
  const long before = g_allocations.load();
  {
    // (Board lives on the stack; the fake HAL's containers are given room first.)
    static Board b;
    b.hal.tx.reserve(1 << 20);
    const long start = g_allocations.load();
    for (const char* cmd : {"", "rate 200", "range 75", "filter 3", "mode ascii", "format armtrack",
                            "imus 1", "status", "start"}) {
      for (const char* c = cmd; *c; ++c) b.hal.rx.push_back(static_cast<std::uint8_t>(*c));
      b.hal.rx.push_back('\r');
      b.fw.poll();
    }
    for (int i = 0; i < 2000; ++i) {
      b.hal.now += 1000;
      b.fw.poll();
    }
    EXPECT_GT(b.hal.tx.size(), 10000u);
    EXPECT_LT(b.hal.tx.size(), std::size_t{1} << 20);  // no reallocation of the fake's buffer
    // std::deque may allocate a block for the typed bytes; none of that is the firmware's.
    EXPECT_LE(g_allocations.load() - start, 2) << "the firmware allocated";
  }
  (void)before;
}

// Link-level proof: the firmware objects reference no allocator and no exception machinery.
TEST(Firmware, LibraryReferencesNoHeapOrExceptions) {
  if (armtrack::testing::kSanitized)
    GTEST_SKIP() << "a sanitizer build: its runtime's calls are in every object (the plain build checks)";
  const auto root = armtrack::testing::armtrack_exe().parent_path().parent_path();
  const std::vector<std::filesystem::path> libs = {root /
                                                   "src/armtrack/firmware/libarmtrack_firmware.a"};
  for (const auto& lib : libs) {
    if (!std::filesystem::exists(lib)) GTEST_SKIP() << lib << " not built";
    const auto r = armtrack::testing::run_command("nm -C --undefined-only '" + lib.string() + "'");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    for (const char* sym : {"operator new", "malloc", "calloc", "realloc", "__cxa_throw",
                            "__cxa_allocate_exception", "__cxa_begin_catch"})
      EXPECT_EQ(r.output.find(sym), std::string::npos) << lib << " references " << sym;
  }
  // The protocol encoder the firmware calls, member by member of its library.
  const auto proto = root / "src/armtrack/protocol/libarmtrack_protocol.a";
  const auto r = armtrack::testing::run_command("nm -C --undefined-only '" + proto.string() + "'");
  const auto begin = r.output.find("encoder.cpp.o:");
  ASSERT_NE(begin, std::string::npos) << r.output;
  const auto end = r.output.find(".o:", begin + 14);
  const std::string encoder = r.output.substr(begin, end - begin);
  for (const char* sym : {"operator new", "malloc", "__cxa_throw"})
    EXPECT_EQ(encoder.find(sym), std::string::npos) << "encoder references " << sym;
}
