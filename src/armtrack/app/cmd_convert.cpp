// `armtrack convert --input LOG.atlog --output PATH`: a raw log (from `armtrack record`, also one
// cut off by a crash) → PATH.csv (IMU CSV, SI) and PATH.txt (thesis text), byte-identical to
// what `record` writes, because the same decoder and writer run over the same bytes.
#include <cstdio>

#include "armtrack/app/command.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/core/output_file.hpp"
#include "armtrack/io/recording.hpp"

namespace armtrack::app {
namespace {

int run_convert(const std::string& input, const std::string& output, bool salvage) {
  io::SessionPaths paths = io::session_paths(output);
  paths.log = input;
  check_outputs({{"--output", paths.csv}, {"--output", paths.txt}}, {input});
  io::SessionDecoder session(paths);
  const io::LogReadResult r = io::decode_raw_log(input, session);
  if (r.damaged_regions > 0) {
    const std::string skipped = std::to_string(r.damaged_regions) + " damaged stretch(es), " +
                                std::to_string(r.skipped_bytes) + " bytes skipped";
    if (!salvage)
      throw InputError(r.damage + " (" + skipped + "; --salvage converts around them)");
    std::fprintf(stderr, "armtrack convert: warning: %s (%s)\n", r.damage.c_str(),
                 skipped.c_str());
  }
  if (!r.tail_error.empty()) {
    const bool truncated = r.tail_error.find("truncated") != std::string::npos;
    if (!truncated && !salvage)
      throw InputError(r.tail_error + " (--salvage converts the part before it)");
    std::fprintf(stderr, "armtrack convert: warning: %s\n", r.tail_error.c_str());
  }
  session.commit();
  std::fprintf(stderr, "armtrack convert: %llu samples -> %s, %s (%llu lost frames)\n",
               static_cast<unsigned long long>(session.rows()), paths.csv.c_str(),
               paths.txt.c_str(), static_cast<unsigned long long>(session.stats().lost_frames));
  return 0;
}

const Registration reg{
    "convert", "Convert a raw log (.atlog) into the IMU CSV and the thesis text file",
    [](CLI::App& sub) {
      auto input = std::make_shared<std::string>();
      auto output = std::make_shared<std::string>();
      auto salvage = std::make_shared<bool>(false);
      sub.add_option("--input", *input, "Raw log written by `armtrack record`")->required();
      sub.add_option("--output", *output, "Output stem: PATH.csv and PATH.txt")->required();
      sub.add_flag("--salvage", *salvage,
                   "Convert around damaged records (skipped up to the next valid one) and up to "
                   "a corrupt tail instead of failing (a cut-off tail is always converted up to "
                   "the cut, with a warning)");
      return [input, output, salvage] { return run_convert(*input, *output, *salvage); };
    }};

}  // namespace
}  // namespace armtrack::app
