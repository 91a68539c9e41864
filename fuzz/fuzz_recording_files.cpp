// Fuzz target: the recording readers — a raw log (.atlog) converted to session files as
// `armtrack convert` does, and an IMU CSV read as `orient`/`arm`/`allan --imu` read it. Byte 0
// chooses the reader, the rest is the file. Accepting, recovering the good part or refusing
// with InputError are fine; another exception, a crash or a sanitizer report is a defect.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "armtrack/io/csv.hpp"
#include "armtrack/io/imu_csv.hpp"
#include "armtrack/io/recording.hpp"
#include "fuzz_support.hpp"

using namespace armtrack;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  fuzz::expect_clean_refusal([&] {
    if (data[0] % 2 == 0) {
      const auto log = fuzz::input_file(data + 1, size - 1, "in.atlog");
      io::SessionDecoder session(io::session_paths(fuzz::scratch_dir() / "out"));
      const io::LogReadResult r = io::decode_raw_log(log, session);
      if (r.valid_bytes > r.file_bytes) std::abort();
      if (session.has_config()) session.commit();
    } else {
      const io::CsvTable table = io::read_csv(fuzz::input_file(data + 1, size - 1, "in.csv"));
      for (const std::string& segment : io::imu_segments(table))
        (void)io::imu_from_table(table, segment);
    }
  });
  return 0;
}
