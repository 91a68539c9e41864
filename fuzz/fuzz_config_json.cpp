// Fuzz target: the JSON files a user or a hostile client hands armtrack — arm.json, a training
// plan, a calibration file, noise parameters, an IMU error profile, a raw log's config record.
// Byte 0 chooses the parser, the rest is the text. A parser may accept the text or refuse it
// with InputError/UsageError (the one-line error the command prints); anything else — another
// exception, a crash, a sanitizer report — is a defect.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "armtrack/arm/arm_config.hpp"
#include "armtrack/calib/calibration_file.hpp"
#include "armtrack/io/recording.hpp"
#include "armtrack/noise/noise_params_file.hpp"
#include "armtrack/sim/imu_error_profile.hpp"
#include "armtrack/train/plan.hpp"
#include "fuzz_support.hpp"

using namespace armtrack;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  fuzz::expect_clean_refusal([&] {
    switch (data[0] % 6) {
      case 0: {
        const arm::ArmConfig c = arm::parse_arm_config(text);
        // What was accepted writes and reads back.
        (void)arm::parse_arm_config(arm::arm_config_json(c));
        break;
      }
      case 1: {
        const train::TrainingPlan p = train::parse_plan(text);
        (void)train::parse_plan(train::plan_to_json(p).dump());
        break;
      }
      case 2: (void)calib::from_json(text, "calibration.json"); break;
      case 3:
        (void)noise::read_noise_params(
            fuzz::input_file(data + 1, size - 1, "noise.json"));
        break;
      case 4: (void)sim::ImuErrorProfile::from_json_text(text, "profile.json"); break;
      case 5: (void)io::SessionConfig::from_json(text, "log"); break;
    }
  });
  return 0;
}
