// sca view: the page for a short Fig. 6 run, checked as data (the scene JSON
// against the trace, an independent record of the same run) and in a real
// browser (headless Chromium screenshots: the robot is drawn, and it moves
// with the frame chosen in the URL, the slider's state).
#include "../cli/cli_test_util.hpp"
#include "png_decode.hpp"

#include <sca/runner/trace_csv.hpp>
#include <sca/runner/view.hpp>

#include <gtest/gtest.h>
#include <zlib.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace sca::testing {
namespace {

const char* const kChromium = "/usr/bin/chromium";

/// A 2.5 s Fig. 6 target file (the yellow-zone crossing happens early).
fs::path writeShortFig6(const Scratch& s) {
  std::string yaml = readText(fs::path(SCA_SOURCE_DIR) / "models/asimo/fig6.yaml");
  const auto r = yaml.find("robot: .");
  const auto d = yaml.find("duration: 6.0");
  if (r == std::string::npos || d == std::string::npos) return {};
  yaml.replace(d, 13, "duration: 2.5");
  yaml.replace(r, 8, "robot: " + (fs::path(SCA_SOURCE_DIR) / "models/asimo").string());
  const fs::path p = s / "fig6_short.yaml";
  writeText(p, yaml);
  return p;
}

/// The flat number array `"key":[...]` of the run-th run in the scene JSON (null -> NaN).
std::vector<double> jsonArray(const std::string& page, const std::string& key, int run = 0) {
  std::size_t at = page.find("\"runs\":[");
  for (int k = 0; k <= run && at != std::string::npos; ++k) at = page.find("{\"label\":", at + 1);
  at = page.find("\"" + key + "\":[", at);
  if (at == std::string::npos) return {};
  at += key.size() + 4;
  std::vector<double> out;
  while (at < page.size() && page[at] != ']') {
    const std::size_t end = page.find_first_of(",]", at);
    const std::string tok = page.substr(at, end - at);
    out.push_back(tok == "null" ? std::nan("") : std::strtod(tok.c_str(), nullptr));
    at = end + (page[end] == ',' ? 1 : 0);
  }
  return out;
}

class ViewerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::is_regular_file(runner::kDefaultThreeJs))
      GTEST_SKIP() << runner::kDefaultThreeJs << " is absent: install Debian's libjs-three (scripts/install-deps.sh)";
    fig6_ = writeShortFig6(s_);
    ASSERT_FALSE(fig6_.empty()) << "models/asimo/fig6.yaml changed its robot/duration lines";
    const Result r = s_.sca({"run", fig6_.string(), "--out", (s_ / "run").string(), "--html"});
    ASSERT_TRUE(r.code == 0 || r.code == 1) << r.err;
    page_ = readText(s_ / "run/run.html");
    ASSERT_FALSE(page_.empty()) << "sca run --html wrote no run/run.html";
  }
  Scratch s_;
  fs::path fig6_;
  std::string page_;
};

TEST_F(ViewerTest, PageIsSelfContained) {
  EXPECT_NE(page_.find("REVISION=\"111\""), std::string::npos) << "three.js is not inlined";
  EXPECT_EQ(page_.find("<script src"), std::string::npos);
  EXPECT_EQ(page_.find("<link"), std::string::npos);
  EXPECT_EQ(page_.find("@SCA_"), std::string::npos) << "a template marker was left";
  // three.js + the scene in one file, not megabytes more than needed.
  EXPECT_LT(page_.size(), 6u << 20);
}

TEST_F(ViewerTest, SceneMatchesTheTrace) {
  const runner::TraceTable trace = runner::readTrace((s_ / "run/trace.csv").string());
  const auto t = jsonArray(page_, "t"), pose = jsonArray(page_, "pose"), p = jsonArray(page_, "p"),
             d = jsonArray(page_, "d"), zone = jsonArray(page_, "zone");
  const std::size_t n = trace.rows();
  ASSERT_EQ(t.size(), n) << "a 2.5 s run fits in --max-frames: every step is a frame";
  ASSERT_GT(n, 100u);
  // The effector link's pose in the page (FK of the trace's q) is where the
  // runner put the effector (trace column l_hand_x/y/z): same column mapping.
  const std::size_t nl = pose.size() / (7 * n);
  ASSERT_EQ(pose.size(), 7 * n * nl);
  const int hx = trace.column("l_hand_x");
  ASSERT_GE(hx, 0);
  // Find the geometric link whose origin matches the hand at step 0, then check every step.
  int best = -1;
  double best_err = 1e9;
  for (std::size_t l = 0; l < nl; ++l) {
    double e = 0;
    for (int k = 0; k < 3; ++k) e += std::abs(pose[7 * l + k] - trace.numbers[hx + k][0]);
    if (e < best_err) best_err = e, best = static_cast<int>(l);
  }
  ASSERT_LT(best_err, 1e-4);
  double max_err = 0, max_p_err = 0, max_q_norm_err = 0;
  int pairs = 0, yellow = 0;
  const int dcol = trace.column("min_distance");
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_NEAR(t[i], trace.numbers[0][i], 1e-6);
    for (int k = 0; k < 3; ++k)
      max_err = std::max(max_err, std::abs(pose[7 * (i * nl + best) + k] - trace.numbers[hx + k][i]));
    for (std::size_t l = 0; l < nl; ++l) {
      const double* qv = &pose[7 * (i * nl + l) + 3];
      max_q_norm_err = std::max(max_q_norm_err, std::abs(std::sqrt(qv[0] * qv[0] + qv[1] * qv[1] + qv[2] * qv[2] + qv[3] * qv[3]) - 1.0));
    }
    // |p_b - p_a| is the reported distance (eq. 6's p), recomputed from the posed primitives.
    const double dist = trace.numbers[dcol][i];
    EXPECT_EQ(std::isnan(d[i]), std::isnan(dist));
    if (!std::isnan(p[6 * i]) && dist > 0) {
      const double len = std::sqrt(std::pow(p[6 * i + 3] - p[6 * i], 2) + std::pow(p[6 * i + 4] - p[6 * i + 1], 2) +
                                   std::pow(p[6 * i + 5] - p[6 * i + 2], 2));
      max_p_err = std::max(max_p_err, std::abs(len - dist));
      ++pairs;
    }
    if (zone[i] >= 2) ++yellow;
  }
  EXPECT_LT(max_err, 2e-5) << "effector link pose vs trace effector position";
  EXPECT_LT(max_p_err, 5e-5) << "closest-point vector length vs trace min_distance";
  EXPECT_LT(max_q_norm_err, 1e-4);
  EXPECT_GT(pairs, static_cast<int>(n / 2));
  EXPECT_GT(yellow, 0) << "the Fig. 6 move should enter the yellow zone";
}

TEST_F(ViewerTest, MissingThreeJsIsAOneLineError) {
  const Result r = s_.sca({"view", (s_ / "run").string(), "-o", (s_ / "x.html").string(), "--three",
                           (s_ / "no-such-three.js").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no-such-three.js"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("libjs-three"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(s_ / "x.html"));
  const Result bad = s_.sca({"view", (s_ / "nothing").string(), "-o", (s_ / "x.html").string()});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("not a run folder"), std::string::npos) << bad.err;
}

// ---------- in the browser ----------

/// Screenshot of `page`#`hash` with headless Chromium (a fresh profile each time).
Image screenshot(const Scratch& s, const fs::path& page, const std::string& hash, const std::string& name) {
  const fs::path png = s / (name + ".png"), profile = s / ("profile-" + name), log = s / (name + ".log");
  fs::create_directories(profile);
  const std::string url = "file://" + fs::absolute(page).string() + "#" + hash;
  const std::string cmd = std::string("timeout 90 ") + kChromium +
                          " --headless --no-sandbox --disable-gpu --enable-unsafe-swiftshader --disable-quic"
                          " --no-first-run --disable-background-networking --disable-component-update --disable-sync"
                          " --hide-scrollbars --virtual-time-budget=4000 --user-data-dir=" +
                          shellQuote(profile.string()) + " --window-size=1200,720 --screenshot=" +
                          shellQuote(png.string()) + " " + shellQuote(url) + " > " + shellQuote(log.string()) +
                          " 2>&1 < /dev/null";
  const int status = std::system(cmd.c_str());
  if (!fs::is_regular_file(png))
    throw std::runtime_error("chromium wrote no screenshot (exit " + std::to_string(status) + "): " + readText(log));
  return decodePng(png.string());
}

struct Box {
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
  long count = 0;
};
/// Pixels where a and b differ clearly (any channel by more than 24) inside [x0, x1).
Box diff(const Image& a, const Image& b, int x0, int x1) {
  Box r;
  for (int y = 0; y < a.height; ++y)
    for (int x = x0; x < x1; ++x) {
      const auto *p = a.at(x, y), *q = b.at(x, y);
      if (std::abs(p[0] - q[0]) > 24 || std::abs(p[1] - q[1]) > 24 || std::abs(p[2] - q[2]) > 24) {
        ++r.count;
        r.x0 = std::min(r.x0, x), r.y0 = std::min(r.y0, y), r.x1 = std::max(r.x1, x), r.y1 = std::max(r.y1, y);
      }
    }
  return r;
}

class ViewerBrowserTest : public ViewerTest {
 protected:
  void SetUp() override {
    if (access(kChromium, X_OK) != 0)
      GTEST_SKIP() << kChromium << " is absent: install Debian's chromium to run the browser tests of sca view";
    ViewerTest::SetUp();
  }
};

// The page's layout: a 40 px header, a 46 px control bar, the curves in the
// right 430 px; the 3-D view is the rest.
constexpr int kW = 1200, kH = 720, kCurves = 430, kView = kW - kCurves;

TEST_F(ViewerBrowserTest, DrawsTheRobotAndFollowsTheSlider) {
  const fs::path page = s_ / "run/run.html";
  const Image f0 = screenshot(s_, page, "frame=0", "f0");
  const Image hidden = screenshot(s_, page, "frame=0&hide=robot", "hidden");
  const Image f1 = screenshot(s_, page, "frame=300", "f300");
  ASSERT_EQ(f0.width, kW);
  ASSERT_EQ(f0.height, kH);
  // The robot: what disappears when it is hidden. Plenty of pixels, within the
  // 3-D view, around its centre (the camera frames the robot).
  const Box robot = diff(f0, hidden, 0, kW);
  const Box moved = diff(f0, f1, 0, kView);
  std::printf("robot: %ld px in [%d,%d]x[%d,%d]; frame 300 vs 0: %ld px differ\n", robot.count, robot.x0, robot.x1,
              robot.y0, robot.y1, moved.count);
  EXPECT_GT(robot.count, 15000) << "too few robot pixels";
  EXPECT_LT(robot.x1, kView) << "robot pixels outside the 3-D view";
  EXPECT_GT(robot.y0, 40);
  EXPECT_LT(robot.y1, kH - 46);
  EXPECT_LT(std::abs((robot.x0 + robot.x1) / 2 - kView / 2), kView / 4);
  // Robot pixels differ from the background: count non-background pixels in its box.
  const std::uint8_t* bg = hidden.at(5, kH / 2);
  long non_bg = 0;
  for (int y = robot.y0; y <= robot.y1; ++y)
    for (int x = robot.x0; x <= robot.x1; ++x) {
      const auto* p = f0.at(x, y);
      non_bg += std::abs(p[0] - bg[0]) + std::abs(p[1] - bg[1]) + std::abs(p[2] - bg[2]) > 30;
    }
  EXPECT_GT(non_bg, robot.count / 2);
  // Another frame moves the arm: the 3-D view changes (the arm is a small part of the robot).
  EXPECT_GT(moved.count, 800) << "frame 300 looks like frame 0";
  EXPECT_LT(moved.count, robot.count * 2);
  // And the cursor moves in the curves.
  EXPECT_GT(diff(f0, f1, kView + 1, kW).count, 50) << "the curve cursor did not move";
}

TEST_F(ViewerBrowserTest, TwoRunsSideBySide) {
  const fs::path page = s_ / "cmp.html";
  const Result r = s_.sca({"view", (s_ / "run").string(), "--compare", "none", "-o", page.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const Image both = screenshot(s_, page, "frame=250", "both");
  const Image none = screenshot(s_, page, "frame=250&hide=robot", "none");
  // Each half of the 3-D view holds a robot.
  const Box left = diff(both, none, 0, kView / 2 - 2), right = diff(both, none, kView / 2 + 2, kView);
  std::printf("robot pixels: left %ld, right %ld\n", left.count, right.count);
  EXPECT_GT(left.count, 8000);
  EXPECT_GT(right.count, 8000);
}

// The ball scenario (models/asimo/obstacles.yaml, episode 0): the ball and
// its yellow-zone shell are drawn (what disappears with hide=obstacles), and
// they move with the recorded time (the ball crosses at 1 m/s from 1.5 s on).
TEST_F(ViewerBrowserTest, DrawsTheObstaclesMoving) {
  const Result r = s_.sca({"run", (fs::path(SCA_SOURCE_DIR) / "models/asimo/obstacles.yaml").string(), "--episode", "0",
                           "--out", (s_ / "ball").string(), "--html"});
  ASSERT_TRUE(r.code == 0 || r.code == 1) << r.err;
  const fs::path page = s_ / "ball/run.html";
  ASSERT_NE(readText(page).find("\"obstacles\":[{\"name\":\"ball\""), std::string::npos);
  // Frames are steps here (fewer than 2000): at 2.3 s the ball is in front of the hands.
  const Box a = diff(screenshot(s_, page, "frame=460", "a"), screenshot(s_, page, "frame=460&hide=obstacles", "a0"), 0, kView);
  std::printf("ball: %ld px in [%d,%d]x[%d,%d] at 2.3 s\n", a.count, a.x0, a.x1, a.y0, a.y1);
  EXPECT_GT(a.count, 500) << "no ball drawn at 2.3 s";
  EXPECT_LT(a.x1, kView);
  // Its offset per frame follows the waypoints: held until 1.5 s, then 1 m/s along y.
  const std::vector<double> off = jsonArray(readText(page), "obst");
  ASSERT_GT(off.size(), 3u * 541);
  EXPECT_NEAR(off[3 * 200 + 1], 0.0, 1e-9);
  EXPECT_NEAR(off[3 * 460 + 1], 2.3 - 1.5, 1e-6);
  EXPECT_NEAR(off[3 * 540 + 1], 2.7 - 1.5, 1e-6);
}

}  // namespace
}  // namespace sca::testing
