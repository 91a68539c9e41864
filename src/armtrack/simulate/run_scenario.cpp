#include "armtrack/simulate/run_scenario.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "armtrack/arm/arm_config.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/io/atomic_file.hpp"
#include "armtrack/io/csv.hpp"
#include "armtrack/io/imu_csv.hpp"
#include "armtrack/protocol/counter_grouper.hpp"
#include "armtrack/protocol/decoder.hpp"
#include "armtrack/protocol/device_codec.hpp"
#include "armtrack/sim/cable_foreign.hpp"
#include "armtrack/sim/scenario.hpp"
#include "armtrack/sim/virtual_device.hpp"
#include "armtrack/simulate/simulated_arm.hpp"
#include "armtrack/simulate/training_patient.hpp"

namespace armtrack::simulate {
namespace {

nlohmann::json matrix_json(const Eigen::Matrix3d& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < 3; ++i) rows.push_back({m(i, 0), m(i, 1), m(i, 2)});
  return rows;
}

nlohmann::json vec_json(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}

/// The drawn errors of every IMU: the truth a calibration must recover.
std::string truth_json(const ScenarioRun& run, const sim::Scenario& sc,
                       const sim::ImuErrorProfile& profile) {
  nlohmann::json j{{"scenario", run.scenario}, {"seed", run.seed},       {"seconds", sc.duration()},
                   {"rate_hz", sc.rate_hz()},  {"errors", run.errors}, {"profile", profile.name}};
  nlohmann::json imus = nlohmann::json::object();
  const auto segments = sc.segments();
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const sim::ImuErrorModel& m = sc.error_model(static_cast<int>(i));
    const sim::DeviceErrors& d = m.device();
    const sim::ImuErrorProfile& p = m.profile();
    const bool temp = p.enabled.temperature;
    imus[segments[i].empty() ? "imu" : segments[i]] = {
        {"gyro_bias", vec_json(d.gyro_bias)},
        {"acc_bias", vec_json(d.acc_bias)},
        {"gyro_matrix", matrix_json(d.gyro_matrix)},
        {"acc_matrix", matrix_json(d.acc_matrix)},
        {"gyro_temp_coeff", vec_json(temp ? p.gyro.temp_coeff : Vec3::Zero())},
        {"gyro_temp_coeff2", vec_json(temp ? p.gyro.temp_coeff2 : Vec3::Zero())},
        {"acc_temp_coeff", vec_json(temp ? p.acc.temp_coeff : Vec3::Zero())},
        {"acc_temp_coeff2", vec_json(temp ? p.acc.temp_coeff2 : Vec3::Zero())},
        {"reference_temp_c", p.reference_temp_c}};
  }
  j["imus"] = imus;
  return j.dump(2) + "\n";
}

/// arm.json text with the scenario's further top-level keys (unchanged when there are none).
std::string with_additions(const std::string& arm_json, const std::string& additions) {
  if (additions.empty()) return arm_json;
  nlohmann::json j = nlohmann::json::parse(arm_json);
  j.update(nlohmann::json::parse(additions));
  return j.dump(2) + "\n";
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  io::AtomicFile f(path);
  f.stream() << text;
  f.commit();
}

/// The board's settings for the scenario: its rate, IMUs and wire format, the filter of its
/// error profile, streaming from power-up.
firmware::FirmwareSettings board_settings(const sim::Scenario& sc, protocol::WireFormat wire) {
  firmware::FirmwareSettings fw;
  fw.sample_period_us = static_cast<std::uint32_t>(std::lround(1e6 / sc.rate_hz()));
  fw.imu_count = static_cast<std::uint8_t>(sc.segments().size());
  fw.wire = wire;
  fw.streaming = true;
  const sim::ImuErrorProfile& profile = sc.error_model(0).profile();
  int log2_taps = 0;
  while ((2 << log2_taps) <= profile.filter_taps) ++log2_taps;
  fw.filter_log2_taps = static_cast<std::uint8_t>(log2_taps);
  return fw;
}

std::filesystem::path create_output_folder(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    throw InputError(dir.string() + ": cannot create the output folder (" + ec.message() + ")");
  }
  return dir;
}

}  // namespace

ScenarioRunResult run_scenario(const ScenarioRun& run, const ScenarioRunHooks& hooks) {
  register_training_scenarios();
  sim::ScenarioOptions so;
  so.seconds = run.seconds;
  so.seed = run.seed;
  so.errors = run.errors;
  if (run.cable_model != "cs109av" && run.cable_model != "foreign") {
    throw UsageError("--cable-model must be cs109av or foreign (got '" + run.cable_model + "')");
  }
  const bool foreign_cable = run.cable_model == "foreign" && run.errors;
  so.cable_rest_shifts = !foreign_cable;
  if (!run.profile.empty()) so.profile = sim::ImuErrorProfile::load(run.profile);
  std::unique_ptr<sim::Scenario> sc = sim::make_scenario(run.scenario, so);
  const std::vector<std::string> segments = sc->segments();
  const int imus = static_cast<int>(segments.size());
  if (run.wire.format == protocol::Format::kThesis && (imus > 1 || sc->has_cable())) {
    throw UsageError("scenario '" + run.scenario +
                     "' has several IMUs or a cable sensor: the thesis format carries neither "
                     "(use --format armtrack)");
  }
  const std::filesystem::path dir = create_output_folder(run.output);

  const firmware::FirmwareSettings fw = board_settings(*sc, run.wire);
  const sim::ImuErrorProfile& profile = sc->error_model(0).profile();
  protocol::DeviceConfig config;
  config.gyro_range = fw.gyro_range;
  config.sample_period_us = fw.sample_period_us;

  sim::LinearAdcEquivalentCableSource cs109av(sc->source(), sim::CableSensorParams{},
                                              run.seed * 7919 + 1);
  // The foreign sensor's reading goes through the board's 12-bit ADC (0..115 mm at 35.5 LSB/mm).
  sim::ForeignCableSource foreign(
      sc->source(), sim::ForeignCableParams::draw(run.seed).with_stroke_at_most(112.0),
      run.seed * 7919 + 1, sim::CableSensorParams{}.rest_mm);
  sim::BoardSource& source =
      foreign_cable ? static_cast<sim::BoardSource&>(foreign) : static_cast<sim::BoardSource&>(cs109av);
  sim::VirtualBoard board(source, fw);

  const bool cable = sc->has_cable();
  std::vector<std::string> columns{"t"};
  for (const std::string& seg : segments) {
    for (const std::string& c : io::imu_columns(seg, false, true, false)) columns.push_back(c);
  }
  if (cable) columns.push_back("cable_mm");
  io::CsvWriter imu_csv(dir / "imu.csv", columns);
  io::CsvWriter truth_csv(dir / "truth.csv", sc->truth_columns());
  io::AtomicFile device_bin(dir / "device.bin", std::ios::out | std::ios::binary);

  protocol::Decoder decoder(run.wire);
  protocol::CounterGrouper grouper(static_cast<std::size_t>(imus));
  std::vector<std::uint8_t> bytes;
  std::vector<protocol::RawFrame> frames;
  ScenarioRunResult result;
  std::vector<double> row, truth_row;

  // One imu.csv row and its truth.csv row per counter that has every IMU's sample.
  const auto write_rows = [&](const protocol::CounterGroup& group) {
    if (!group.complete()) {
      ++result.incomplete;
      return;
    }
    const double t = group.samples[0]->t;
    row.clear();
    row.push_back(t);
    for (std::size_t i = 0; i < group.slots; ++i)
      io::append_imu_values(row, *group.samples[i], false, true, false);
    if (cable) row.push_back(group.samples[0]->cable_mm);
    imu_csv.row(row);
    sc->truth_row(t, truth_row);
    truth_csv.row(truth_row);
    ++result.rows;
  };

  const double duration = sc->duration();
  const auto end_us = static_cast<std::uint64_t>(std::llround(duration * 1e6));
  constexpr std::uint64_t kChunkUs = 200000;
  for (std::uint64_t t_us = 0; t_us < end_us;) {
    if (hooks.interrupted && hooks.interrupted())
      throw InputError("interrupted; no output written");
    t_us = std::min(end_us, t_us + kChunkUs);
    board.advance_to(t_us - 1);  // samples at times < duration
    bytes.clear();
    board.take_output(bytes);
    device_bin.stream().write(reinterpret_cast<const char*>(bytes.data()),
                              static_cast<std::streamsize>(bytes.size()));
    frames.clear();
    decoder.feed(bytes, frames);
    for (const protocol::RawFrame& f : frames) {
      const ImuSample s = protocol::to_imu_sample(f, config, run.wire.format);
      if (s.sensor_id >= imus) continue;
      if (auto group = grouper.add(s.sensor_id, s)) write_rows(*group);
    }
    if (hooks.progress)
      hooks.progress(duration, static_cast<int>(100.0 * static_cast<double>(t_us) / end_us));
  }
  if (auto group = grouper.flush()) write_rows(*group);

  imu_csv.commit();
  truth_csv.commit();
  device_bin.commit();
  write_text(dir / "profile.json", profile.to_json_text());
  write_text(dir / "truth.json", truth_json(run, *sc, profile));
  if (const auto arm = sc->arm_description()) {
    write_text(dir / "arm.json", with_additions(arm::arm_config_json(arm_config_of(*arm)),
                                                sc->arm_json_additions()));
  }
  for (const auto& [name, content] : sc->extra_files()) write_text(dir / name, content);
  result.duration_s = duration;
  result.rate_hz = 1e6 / fw.sample_period_us;
  return result;
}

}  // namespace armtrack::simulate
