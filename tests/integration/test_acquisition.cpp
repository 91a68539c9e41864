// The acquisition chain end to end: `armtrack emulate` on a pty, `armtrack record` through the
// serial path, a plain-termios client (no project code) on the same pty, `armtrack convert` of
// the raw log, and the one-line errors of each failure.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "armtrack/io/csv.hpp"
#include "testing.hpp"

namespace {

using armtrack::testing::armtrack_exe;
using armtrack::testing::run_armtrack;
using armtrack::testing::run_command;
using armtrack::testing::TempDir;

/// `armtrack emulate ARGS` in the background; its first stdout line is the pty path.
class Emulator {
 public:
  explicit Emulator(const std::string& args) {
    int out[2];
    if (::pipe(out) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(out[1], 1);
      ::close(out[0]);
      const std::string cmd = "exec '" + armtrack_exe().string() + "' emulate " + args;
      ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    ::close(out[1]);
    FILE* f = ::fdopen(out[0], "r");
    char line[256] = {};
    if (std::fgets(line, sizeof line, f)) path_ = line;
    while (!path_.empty() && (path_.back() == '\n' || path_.back() == '\r')) path_.pop_back();
    std::fclose(f);
  }
  ~Emulator() { stop(); }
  const std::string& path() const { return path_; }
  /// SIGTERM (clean shutdown: writes --truth) and wait.
  int stop() {
    if (pid_ <= 0) return status_;
    ::kill(pid_, SIGTERM);
    int st = 0;
    ::waitpid(pid_, &st, 0);
    pid_ = -1;
    status_ = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return status_;
  }

 private:
  pid_t pid_ = -1;
  int status_ = -1;
  std::string path_;
};

std::map<long, std::vector<double>> rows_by_counter(const armtrack::io::CsvTable& t,
                                                    const std::vector<std::string>& cols) {
  std::map<long, std::vector<double>> m;
  const auto c = t.index("counter");
  for (std::size_t r = 0; r < t.rows(); ++r) {
    std::vector<double> v;
    for (const auto& name : cols) v.push_back(t.at(r, t.index(name)));
    m[static_cast<long>(t.at(r, c))] = v;
  }
  return m;
}

std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A terminal program's view: plain POSIX termios, nothing from armtrack.
class PlainTermiosClient {
 public:
  explicit PlainTermiosClient(const std::string& path) {
    fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY);
    if (fd_ < 0) return;
    termios tio{};
    ::tcgetattr(fd_, &tio);
    tio.c_iflag &=
        ~static_cast<tcflag_t>(IGNBRK | BRKINT | PARMRK | ISTRIP | INLCR | IGNCR | ICRNL | IXON);
    tio.c_oflag &= ~static_cast<tcflag_t>(OPOST);
    tio.c_lflag &= ~static_cast<tcflag_t>(ECHO | ECHONL | ICANON | ISIG | IEXTEN);
    tio.c_cflag &= ~static_cast<tcflag_t>(CSIZE | PARENB | CSTOPB);
    tio.c_cflag |= CS8 | CREAD | CLOCAL;
    ::cfsetispeed(&tio, B115200);
    ::cfsetospeed(&tio, B115200);
    ::tcsetattr(fd_, TCSANOW, &tio);
    ::tcflush(fd_, TCIFLUSH);
  }
  ~PlainTermiosClient() {
    if (fd_ >= 0) ::close(fd_);
  }
  bool ok() const { return fd_ >= 0; }
  void send(const std::string& s) { [[maybe_unused]] auto n = ::write(fd_, s.data(), s.size()); }
  std::string read_for(int ms) {
    std::string got;
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
    while (std::chrono::steady_clock::now() < end) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 20) > 0) {
        char buf[512];
        const ssize_t n = ::read(fd_, buf, sizeof buf);
        if (n > 0) got.append(buf, static_cast<std::size_t>(n));
      }
    }
    return got;
  }

 private:
  int fd_ = -1;
};

}  // namespace

TEST(Acquisition, EmulateRecordFiveSecondsThenATerminalClientThenConvert) {
  TempDir dir;
  const auto truth = dir / "truth.csv";
  Emulator emu("--truth '" + truth.string() + "'");
  ASSERT_FALSE(emu.path().empty());

  // 1. Record 5 s of device time: round(5 s / 10.38 ms) = 482 samples.
  const auto rec = run_armtrack("record --port " + emu.path() + " --duration 5 --output '" +
                                (dir / "session").string() + "'");
  ASSERT_EQ(rec.exit_code, 0) << rec.output;
  const auto csv = armtrack::io::read_csv(dir / "session.csv");
  EXPECT_NEAR(static_cast<double>(csv.rows()), 482.0, 1.0) << rec.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "session.txt"));
  EXPECT_TRUE(std::filesystem::exists(dir / "session.atlog"));
  EXPECT_NE(rec.output.find("0 lost frames"), std::string::npos) << rec.output;

  // 2. An independent terminal client on the same pty: thesis-format ASCII frames.
  {
    PlainTermiosClient term(emu.path());
    ASSERT_TRUE(term.ok());
    term.send("format thesis\rmode ascii\rstart\r");
    const std::string text = term.read_for(700);
    term.send("stop\r");
    std::istringstream lines(text);
    std::string line;
    int frames = 0;
    while (std::getline(lines, line)) {
      int v[10];
      char z = 0;
      if (std::sscanf(line.c_str(), "A,%d,%d,%d,%d,%d,%d,%d,%d,%d,%d,%c", &v[0], &v[1], &v[2],
                      &v[3], &v[4], &v[5], &v[6], &v[7], &v[8], &v[9], &z) == 11 &&
          z == 'Z')
        ++frames;
    }
    EXPECT_GE(frames, 40) << text;  // 0.7 s at 96 Hz ≈ 67
  }

  // 3. Every recorded sample is exactly what the emulator sent.
  ASSERT_EQ(emu.stop(), 0);
  const auto sent = armtrack::io::read_csv(truth);
  const std::vector<std::string> cols{"t",  "gx", "gy",   "gz",       "ax",
                                      "ay", "az", "temp", "cable_mm", "status"};
  const auto want = rows_by_counter(sent, cols);
  const auto got = rows_by_counter(csv, cols);
  ASSERT_EQ(got.size(), csv.rows());
  for (const auto& [counter, values] : got) {
    const auto it = want.find(counter);
    ASSERT_NE(it, want.end()) << "counter " << counter << " was never sent";
    ASSERT_EQ(values, it->second) << "counter " << counter;
  }
  // …with no gap: consecutive counters.
  EXPECT_EQ(got.rbegin()->first - got.begin()->first + 1, static_cast<long>(got.size()));

  // 4. The raw log converts to the very same files.
  const auto conv = run_armtrack("convert --input '" + (dir / "session.atlog").string() +
                                 "' --output '" + (dir / "conv").string() + "'");
  ASSERT_EQ(conv.exit_code, 0) << conv.output;
  EXPECT_EQ(read_file(dir / "conv.csv"), read_file(dir / "session.csv"));
  EXPECT_EQ(read_file(dir / "conv.txt"), read_file(dir / "session.txt"));

  // 5. A cut-off log converts up to the cut with a one-line warning; a corrupt one fails.
  const auto log = dir / "session.atlog";
  std::filesystem::copy_file(log, dir / "cut.atlog");
  std::filesystem::resize_file(dir / "cut.atlog", std::filesystem::file_size(log) - 5);
  const auto cut = run_armtrack("convert --input '" + (dir / "cut.atlog").string() +
                                "' --output '" + (dir / "cut").string() + "'");
  EXPECT_EQ(cut.exit_code, 0) << cut.output;
  EXPECT_NE(cut.output.find("warning: " + (dir / "cut.atlog").string() + ": offset "),
            std::string::npos)
      << cut.output;
  EXPECT_LT(armtrack::io::read_csv(dir / "cut.csv").rows(), csv.rows());
  std::filesystem::copy_file(log, dir / "bad.atlog");
  {
    std::fstream f(dir / "bad.atlog", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(std::filesystem::file_size(log) / 2));
    f.put('\x5A');
    f.put('\xA5');
  }
  const auto bad = run_armtrack("convert --input '" + (dir / "bad.atlog").string() +
                                "' --output '" + (dir / "bad").string() + "'");
  // Exit 1 whether the two bytes hit a payload (CRC mismatch) or a header (bad or overlong
  // length): the live recording's record layout varies from run to run.
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_NE(bad.output.find((dir / "bad.atlog").string() + ": offset "), std::string::npos)
      << bad.output;
  EXPECT_NE(bad.output.find("1 damaged stretch(es)"), std::string::npos) << bad.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.csv"));
  // --salvage: around the damaged record (resynchronised on the next valid one), exit 0, the
  // skipped bytes named; the samples after the damage are kept.
  const auto salvaged = run_armtrack("convert --salvage --input '" + (dir / "bad.atlog").string() +
                                     "' --output '" + (dir / "bad").string() + "'");
  EXPECT_EQ(salvaged.exit_code, 0) << salvaged.output;
  EXPECT_NE(salvaged.output.find("bytes skipped"), std::string::npos) << salvaged.output;
  const auto kept = armtrack::io::read_csv(dir / "bad.csv").rows();
  EXPECT_LT(kept, csv.rows());
  EXPECT_GT(kept, csv.rows() * 9 / 10);
}

TEST(Acquisition, PortThatDoesNotExist) {
  TempDir dir;
  const auto r = run_armtrack("record --port /dev/armtrack-no-such-port --duration 1 --output '" +
                              (dir / "s").string() + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.output, "armtrack record: /dev/armtrack-no-such-port: no such serial port\n");
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(Acquisition, PermissionDenied) {
  TempDir dir;
  const auto port = dir / "port";
  std::ofstream(port) << "";
  std::filesystem::permissions(port, std::filesystem::perms::none);
  // As root permissions are not checked: drop to nobody for this run if possible.
  std::string prefix;
  if (::geteuid() == 0) {
    if (run_command("setpriv --reuid=65534 --regid=65534 --clear-groups true").exit_code != 0)
      GTEST_SKIP() << "running as root without setpriv";
    std::filesystem::permissions(dir.path(), std::filesystem::perms::all);
    prefix = "setpriv --reuid=65534 --regid=65534 --clear-groups ";
  }
  const auto r = run_command(prefix + "'" + armtrack_exe().string() + "' record --port '" +
                             port.string() + "' --duration 1 --output /tmp/armtrack-never");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find(port.string() + ": permission denied"), std::string::npos) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
}

TEST(Acquisition, WrongBaudRateIsGarbage) {
  TempDir dir;
  // A board already streaming (e.g. left on by an earlier session) at 115 200 baud.
  Emulator emu("--baud 115200 --streaming --mode binary");
  const auto r = run_armtrack("record --port " + emu.path() +
                              " --baud 9600 --reconnects 0 "
                              "--duration 2 --output '" +
                              (dir / "s").string() + "'");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("bytes of unrecognisable data — wrong baud rate? the port is at 9600 "
                          "baud"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "s.csv"));
}

TEST(Acquisition, DeviceStopsStreamingThenReconnectAttemptsThenOneLineError) {
  TempDir dir;
  Emulator emu("--stall-after 1.5");
  const auto r = run_armtrack("record --port " + emu.path() +
                              " --timeout 0.5 --reconnects 1 "
                              "--duration 20 --output '" +
                              (dir / "s").string() + "'");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("no data for 0.5 s (device stopped streaming); reconnecting (attempt 1 "
                          "of 1)"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("gave up after 1 reconnect attempts"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("board not responding"), std::string::npos) << r.output;
  // What arrived before the stall is safe in the raw log.
  const auto conv = run_armtrack("convert --input '" + (dir / "s.atlog").string() + "' --output '" +
                                 (dir / "c").string() + "'");
  EXPECT_EQ(conv.exit_code, 0) << conv.output;
  EXPECT_GT(armtrack::io::read_csv(dir / "c.csv").rows(), 50u);
}

TEST(Acquisition, DroppedRadioLinkIsReconnected) {
  TempDir dir;
  Emulator emu("--drop-link-after 1.2");
  const auto r = run_armtrack("record --port " + emu.path() +
                              " --timeout 0.4 --duration 2.5 "
                              "--output '" +
                              (dir / "s").string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("reconnected"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("1 reconnects"), std::string::npos) << r.output;
  const auto csv = armtrack::io::read_csv(dir / "s.csv");
  EXPECT_EQ(csv.rows(), 241u);  // round(2.5 s / 10.38 ms)
  // Device time continues across the reconnect (the counter was not reset): a gap, no reset.
  const auto c = csv.column("counter");
  for (std::size_t i = 1; i < c.size(); ++i) ASSERT_GT(c[i], c[i - 1]);
  EXPECT_GT(c.back() - c.front() + 1, static_cast<double>(c.size()));
  // …and the frames missed across it are counted lost (they used to be forgotten).
  const auto missed = static_cast<long>(c.back() - c.front() + 1) - static_cast<long>(c.size());
  EXPECT_NE(r.output.find(" " + std::to_string(missed) + " lost frames"), std::string::npos)
      << "missed " << missed << "\n" << r.output;
}

TEST(Acquisition, KilledRecordingKeepsItsLog) {
  TempDir dir;
  Emulator emu("");
  const std::string cmd = "'" + armtrack_exe().string() + "' record --port " + emu.path() +
                          " --output '" + (dir / "s").string() + "' 2>/dev/null & p=$!; " +
                          "sleep 2.5; kill -9 $p; wait $p; true";
  run_command(cmd);
  EXPECT_FALSE(std::filesystem::exists(dir / "s.csv"));
  const auto conv = run_armtrack("convert --input '" + (dir / "s.atlog").string() + "' --output '" +
                                 (dir / "c").string() + "'");
  EXPECT_EQ(conv.exit_code, 0) << conv.output;
  // ≈ 2.5 s minus negotiation (~0.8 s) at 96 Hz; everything received was on disk.
  EXPECT_GT(armtrack::io::read_csv(dir / "c.csv").rows(), 100u) << conv.output;
}

TEST(Acquisition, DiskFullStopsTheRecordingWithOneErrorAndKeepsWhatWasWritten) {
  TempDir dir;
  Emulator emu("");
  // The file-size limit (32 KiB) stands for a full disk: no privileges needed.
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = run_command("bash -c \"ulimit -f 32; exec '" + armtrack_exe().string() +
                             "' record --port " + emu.path() +
                             " --duration 60 --reconnects 3 --output '" + (dir / "s").string() +
                             "'\"");
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(30)) << r.output;
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("write failed"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("recording stopped"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("reconnecting"), std::string::npos) << "a full disk is no link loss\n"
                                                              << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "s.csv"));
  const auto conv = run_armtrack("convert --input '" + (dir / "s.atlog").string() + "' --output '" +
                                 (dir / "c").string() + "'");
  EXPECT_EQ(conv.exit_code, 0) << conv.output;
  EXPECT_EQ(conv.output.find("truncated"), std::string::npos) << conv.output;
  EXPECT_GT(armtrack::io::read_csv(dir / "c.csv").rows(), 50u) << conv.output;
}

// Link faults of `emulate --fault` (sim/link_faults.hpp) under `record`: the counts add up
// (every frame the board sent is recorded or counted lost by the decoder, or lies before the
// first / after the last recorded one) and only frames a fault touched are lost. The full set
// runs in bench/bench_link_faults.cpp.
void expect_link_faults_accounted(const std::string& faults) {
  TempDir dir;
  const auto truth = dir / "truth.csv";
  const auto emu_log = dir / "emulate.txt";
  // Faults from 1.5 s on (after the negotiation), each every 0.5 s: ≈ 9 of each kind.
  Emulator emu(faults + " --fault-start 1.5 --fault-every 0.5 --truth '" + truth.string() + "' 2> '" +
               emu_log.string() + "'");
  ASSERT_FALSE(emu.path().empty());
  const auto rec = run_armtrack("record --port " + emu.path() + " --duration 6 --output '" +
                                (dir / "s").string() + "'");
  ASSERT_EQ(rec.exit_code, 0) << rec.output;
  ASSERT_EQ(emu.stop(), 0);
  const std::string emu_text = read_file(emu_log);

  const std::vector<std::string> cols{"t", "gx", "gy", "gz", "ax", "ay", "az", "cable_mm"};
  const auto want = rows_by_counter(armtrack::io::read_csv(truth), cols);
  const auto csv = armtrack::io::read_csv(dir / "s.csv");
  const auto got = rows_by_counter(csv, cols);
  ASSERT_EQ(got.size(), csv.rows()) << "a counter recorded twice";
  ASSERT_GT(got.size(), 300u) << rec.output;
  for (const auto& [counter, values] : got) {
    const auto it = want.find(counter);
    ASSERT_NE(it, want.end()) << "counter " << counter << " was never sent";
    ASSERT_EQ(values, it->second) << "counter " << counter;
  }
  long between = 0;
  for (const auto& [counter, values] : want)
    if (counter > got.begin()->first && counter < got.rbegin()->first && !got.count(counter))
      ++between;
  EXPECT_NE(rec.output.find(" " + std::to_string(between) + " lost frames"), std::string::npos)
      << "lost between recorded frames: " << between << "\n"
      << rec.output;
  // Lost frames were all touched by a fault: emulate reports "N of M frames on the wire touched".
  const auto at = emu_text.find(" frames on the wire touched");
  ASSERT_NE(at, std::string::npos) << emu_text;
  const auto of = emu_text.rfind(" of ", at);
  const long touched = std::stol(emu_text.substr(emu_text.rfind(' ', of - 1) + 1));
  EXPECT_GT(touched, 0) << emu_text;
  EXPECT_LE(between, touched) << emu_text << rec.output;
  // The raw log holds the same.
  const auto conv = run_armtrack("convert --input '" + (dir / "s.atlog").string() + "' --output '" +
                                 (dir / "c").string() + "'");
  ASSERT_EQ(conv.exit_code, 0) << conv.output;
  EXPECT_EQ(read_file(dir / "c.csv"), read_file(dir / "s.csv"));
}

TEST(Acquisition, GarbageBurstsAndDroppedBytesLoseOnlyTheFramesTheyTouch) {
  expect_link_faults_accounted("--fault garbage-bursts --fault drop-bytes");
}

TEST(Acquisition, BaudMismatchWindowsAndAStallLoseOnlyTheFramesTheyTouch) {
  expect_link_faults_accounted(
      "--fault baud-mismatch --fault-mismatch 0.05 --fault stall --fault-stall 0.3");
}
