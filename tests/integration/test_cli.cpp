// The command line's contract (design.md): every subcommand has --help, bad usage exits 2 with one
// line on stderr, never a stack trace.
#include <gtest/gtest.h>

#include <algorithm>
#include <regex>
#include <sstream>
#include <vector>

#include "testing.hpp"

namespace armtrack {
namespace {

using testing::run_armtrack;

std::vector<std::string> subcommands() {
  const auto r = run_armtrack("--help");
  std::vector<std::string> out;
  std::istringstream in(r.output);
  std::string line;
  bool in_list = false;
  while (std::getline(in, line)) {
    if (line.rfind("Subcommands:", 0) == 0) {
      in_list = true;
      continue;
    }
    if (!in_list) continue;
    std::istringstream words(line);
    std::string name;
    if (words >> name) out.push_back(name);
  }
  return out;
}

TEST(Cli, TopLevelHelpAndVersion) {
  const auto help = run_armtrack("--help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("armtrack"), std::string::npos);
  const auto version = run_armtrack("--version");
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_NE(version.output.find("armtrack "), std::string::npos);
}

// `armtrack --version`: "armtrack 0.1.0 (git ee52899)" — the short commit it was built from,
// "-dirty" after it when tracked files had changes, "unknown" when not built from a git checkout.
TEST(Cli, VersionNamesTheReleaseAndTheGitRevision) {
  const auto r = run_armtrack("--version");
  ASSERT_EQ(r.exit_code, 0);
  std::smatch m;
  const std::regex format(
      R"(armtrack [0-9]+\.[0-9]+\.[0-9]+ \(git ([0-9a-f]{7,40}(-dirty)?|unknown)\)\n)");
  ASSERT_TRUE(std::regex_match(r.output, m, format)) << r.output;
  const std::string revision = m[1].str().substr(0, m[1].str().find('-'));
  const auto git = testing::run_command("git -C '" + testing::source_dir().string() +
                                        "' rev-parse --show-toplevel");
  if (revision == "unknown") {
    EXPECT_NE(git.exit_code, 0) << "built from a git checkout but the revision is unknown";
  } else {
    // A commit of this repository (not necessarily HEAD: the tree may have moved on since).
    EXPECT_EQ(testing::run_command("git -C '" + testing::source_dir().string() + "' cat-file -e " +
                                   revision + "^{commit}")
                  .exit_code,
              0)
        << revision << " is not a commit of " << testing::source_dir();
  }
}

TEST(Cli, NoSubcommandOrUnknownOneIsBadUsage) {
  EXPECT_EQ(run_armtrack("").exit_code, 2);
  const auto r = run_armtrack("no-such-command");
  EXPECT_EQ(r.exit_code, 2);
}

TEST(Cli, EverySubcommandHasHelpAndRejectsUnknownFlags) {
  const auto subs = subcommands();
  // The commands design.md and the README promise must all be there (so this test cannot pass on
  // an empty list).
  for (const char* name : {"allan", "arm", "calibrate", "convert", "demo", "emulate", "eval",
                           "orient", "patient", "record", "report", "serve", "session",
                           "simulate", "token"}) {
    EXPECT_NE(std::find(subs.begin(), subs.end(), name), subs.end())
        << "missing subcommand " << name;
  }
  for (const auto& sub : subs) {
    SCOPED_TRACE(sub);
    const auto help = run_armtrack(sub + " --help");
    EXPECT_EQ(help.exit_code, 0) << help.output;
    EXPECT_NE(help.output.find("Usage"), std::string::npos) << help.output;
    const auto bad = run_armtrack(sub + " --definitely-not-a-flag");
    EXPECT_EQ(bad.exit_code, 2) << bad.output;
    EXPECT_EQ(bad.output.find("terminate called"), std::string::npos) << bad.output;
  }
}

}  // namespace
}  // namespace armtrack
