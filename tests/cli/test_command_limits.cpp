// The jerk-limited output stage checked from the outside: traces written by
// the binary with command_shaping=1, every limit by finite differences, on the
// bundled set, Fig. 6 and Fig. 7; the same check finds the unshaped stream
// beyond the limits (so it can fail).
#include "cli_test_util.hpp"
#include "trace_limits.hpp"

#include <gtest/gtest.h>

using sca::testing::Scratch;
namespace fs = std::filesystem;

namespace {

const std::string kModels = std::string(SCA_SOURCE_DIR) + "/models/asimo";

sca::testing::LimitCheck runAndCheck(const Scratch& s, const std::string& file, int episode, bool shaped,
                                     const std::string& tag) {
  const fs::path out = s / tag;
  const auto r = s.sca({"run", file, "--episode", std::to_string(episode), "--param",
                        shaped ? "command_shaping=1" : "command_shaping=0", "--out", out.string()});
  EXPECT_TRUE(r.code == 0 || r.code == 1) << r.err;
  static const auto robot = sca::control::loadRobot(kModels);
  return sca::testing::checkTraceLimits((out / "trace.csv").string(), robot, 0.005);
}

}  // namespace

TEST(CommandLimits, BundledSetTracesKeepEveryLimit) {
  Scratch s;
  // Episodes of the bundled set: the first, and the ones closest to the body
  // or with the largest unshaped jumps.
  for (int e : {0, 7, 22, 43, 44, 83, 98}) {
    const auto c = runAndCheck(s, kModels + "/random-100.yaml", e, true, "e" + std::to_string(e));
    EXPECT_GT(c.steps, 100) << e;
    EXPECT_EQ(c.violations(), 0) << "episode " << e << ": " << c.first;
    EXPECT_GT(c.min_distance, 0.003) << e;
  }
}

TEST(CommandLimits, FigSixAndSevenKeepEveryLimit) {
  Scratch s;
  for (const char* f : {"fig6", "fig7"}) {
    const auto c = runAndCheck(s, kModels + "/" + f + ".yaml", 0, true, f);
    EXPECT_GT(c.steps, 100) << f;
    EXPECT_EQ(c.violations(), 0) << f << ": " << c.first;
    EXPECT_GT(c.min_distance, 0.003) << f;
  }
}

TEST(CommandLimits, TheCheckFindsTheUnshapedStreamBeyondTheLimits) {
  Scratch s;
  const auto c = runAndCheck(s, kModels + "/random-100.yaml", 83, false, "raw");
  EXPECT_GT(c.acceleration, 10) << "the unshaped command should exceed 10 rad/s^2";
  EXPECT_GT(c.jerk, 10);
  EXPECT_GT(c.peak_acceleration, 50.0);
}
