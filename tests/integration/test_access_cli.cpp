// Access from the command line (docs/access.md): `token add|list|revoke` (printed once, never
// listed, one-line errors), `patient plan` (checked by train's parser, refused for a missing
// patient) and `demo --patient` starting with the newest prescribed plan, marking it taken and
// saying so — `--plan` wins over a prescription.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "armtrack/store/session_store.hpp"
#include "testing.hpp"

namespace armtrack {
namespace {

using testing::run_armtrack;
using testing::TempDir;

class AccessCli : public ::testing::Test {
 protected:
  std::string db() const { return "'" + (dir_ / "armtrack.db").string() + "'"; }
  testing::CommandResult arm(const std::string& args) const {
    return run_armtrack(args + " --db " + db());
  }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
    return "'" + (dir_ / name).string() + "'";
  }
  TempDir dir_;
};

TEST_F(AccessCli, TokensArePrintedOnceAndRefusedClearly) {
  ASSERT_EQ(arm("patient add P-01").exit_code, 0);
  auto r = run_armtrack("token add --role therapist --label dr-k --db " + db() + " 2>/dev/null");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string token = r.output.substr(0, r.output.find('\n'));
  EXPECT_EQ(token.size(), 48u) << r.output;
  r = arm("token add --role patient --label home-01 --patient P-01");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("shown this once"), std::string::npos) << r.output;
  r = arm("token list");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("dr-k"), std::string::npos);
  EXPECT_NE(r.output.find("P-01"), std::string::npos);
  EXPECT_EQ(r.output.find(token), std::string::npos) << "token list shows a token";
  EXPECT_EQ(r.output.find(store::sha256_hex(token)), std::string::npos) << "or its hash";

  r = arm("token add --role therapist --label dr-k");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.output,
            "armtrack token: a token labelled 'dr-k' exists already (labels stay unique)\n");
  r = arm("token add --role patient --label home-02");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output,
            "armtrack token: a patient token needs --patient CODE (the patient it belongs to)\n");
  r = arm("token add --role patient --label home-09 --patient P-09");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("no patient 'P-09'"), std::string::npos) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  r = arm("token add --role doctor --label x");
  EXPECT_EQ(r.exit_code, 2) << r.output;

  ASSERT_EQ(arm("token revoke dr-k").exit_code, 0);
  r = arm("token revoke dr-k");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("was revoked already"), std::string::npos) << r.output;
  EXPECT_EQ(arm("token revoke nobody").output, "armtrack token: no token labelled 'nobody'\n");
  for (const char* help : {"token --help", "token add --help", "token list --help",
                           "token revoke --help", "patient plan --help"}) {
    r = run_armtrack(help);
    EXPECT_EQ(r.exit_code, 0) << help;
    EXPECT_NE(r.output.find("--db"), std::string::npos) << help << ": " << r.output;
  }
}

TEST_F(AccessCli, APrescribedPlanIsPlayedByTheNextDemoOnce) {
  ASSERT_EQ(arm("patient add P-01").exit_code, 0);
  const std::string plan = write(
      "plan.json", R"({"rest_s":1,"exercises":[{"exercise":"reach","level":2,"repetitions":3}]})");
  auto r = arm("patient plan P-09 --plan " + plan);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.output,
            "armtrack patient: no patient 'P-09' (add it with `armtrack patient add P-09`)\n");
  r = arm("patient plan P-01 --plan " +
          write("bad.json", R"({"exercises":[{"exercise":"reach","level":7}]})"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("exercises[0].level"), std::string::npos) << r.output;
  r = arm("patient plan P-01 --author dr-k --plan " + plan);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("plan 1 prescribed for patient P-01"), std::string::npos) << r.output;

  const std::string demo = "demo --patient P-01 --seconds 1 --http-port 0 --record-dir '" +
                           (dir_ / "rec").string() + "'";
  r = arm(demo);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find(", plan 1 prescribed by dr-k on "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("dashboard for therapists"), std::string::npos) << r.output;
  store::SessionStore s((dir_ / "armtrack.db").string());
  auto sessions = s.sessions("P-01");
  ASSERT_EQ(sessions.size(), 1u);
  const auto played = nlohmann::json::parse(sessions[0].plan_json);
  EXPECT_EQ(played["exercises"][0]["level"], 2);
  EXPECT_EQ(played["exercises"][0]["repetitions"], 3);
  EXPECT_EQ(s.prescribed_plans("P-01").at(0).taken_by_session, sessions[0].id);
  EXPECT_FALSE(s.pending_plan("P-01"));

  // Taken: the next demo plays its own plan again; --plan wins over a new prescription.
  r = arm(demo);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("prescribed by"), std::string::npos) << r.output;
  ASSERT_EQ(arm("patient plan P-01 --plan " + plan).exit_code, 0);
  r = arm(demo + " --plan " +
          write("own.json", R"({"exercises":[{"exercise":"open_to_width","level":1,"repetitions":1}]})"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("prescribed by"), std::string::npos) << r.output;
  EXPECT_TRUE(s.pending_plan("P-01"));
  sessions = s.sessions("P-01");
  ASSERT_EQ(sessions.size(), 3u);
  EXPECT_EQ(nlohmann::json::parse(sessions[2].plan_json)["exercises"][0]["exercise"],
            "open_to_width");
}

}  // namespace
}  // namespace armtrack
