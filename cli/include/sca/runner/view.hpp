#pragma once
// sca view: a self-contained HTML page replaying one or two `sca run` folders
// in 3-D (three.js, inlined) with the Fig. 6 curves beside it.
//
// Link poses are computed here from the trace's q with the project's own
// forward kinematics (no kinematics in JavaScript): per frame the page gets
// each geometric link's pose, and the primitives once in link coordinates.
#include <sca/control/robot.hpp>
#include <sca/runner/episode.hpp>
#include <sca/runner/trace_csv.hpp>

#include <ostream>
#include <string>
#include <vector>

namespace sca::runner {

/// Where `sca view` reads three.js from at run time (Debian's libjs-three).
inline constexpr const char* kDefaultThreeJs = "/usr/share/javascript/three/three.min.js";

struct ViewOptions {
  std::vector<std::string> dirs;  ///< one or two `sca run` folders
  std::string out;                ///< the HTML file
  std::string compare;            ///< with one folder: rerun its episode with this controller
  std::string three_js;           ///< empty: $SCA_THREE_JS, else kDefaultThreeJs
  long max_frames = 2000;         ///< playback frames per run (the trace is strided to fit)
};
int viewCommand(const ViewOptions& o, std::ostream& out);

/// One run as the viewer shows it.
struct ViewRun {
  std::string label;         ///< e.g. the controller name
  std::string episode_name;
  control::RobotDescription robot;
  RunConfig config;
  TraceTable trace;
  std::string source;        ///< trace file name for messages
  std::vector<loop::WorldObstacle> obstacles;  ///< the episode's obstacles (posed per frame from their motion)
};

/// Reads DIR/summary.json, the target file it names (for the robot) and DIR/trace.csv.
ViewRun loadViewRun(const std::string& dir);
/// Reruns the episode recorded in DIR with `controller` (kept in memory).
ViewRun rerunViewRun(const std::string& dir, const std::string& controller);

/// The scene data (compact JSON) of the runs; throws InputError for a trace
/// that does not match its robot (missing columns, unknown link names).
std::string viewSceneJson(const std::vector<ViewRun>& runs, long max_frames);

/// The page: the embedded template with three.js and the scene inlined.
/// Throws InputError when three_js cannot be inlined (contains "</script").
std::string viewPage(const std::string& scene_json, const std::string& three_js, const std::string& title);

/// Reads three.js (path, else $SCA_THREE_JS, else kDefaultThreeJs); InputError when absent.
std::string readThreeJs(const std::string& path);

}  // namespace sca::runner
