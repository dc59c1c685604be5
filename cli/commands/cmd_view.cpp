// sca view DIR [DIR2] -o run.html: a self-contained 3-D replay of one or two
// `sca run` folders (or one folder and its episode rerun with --compare C).
#include <sca/runner/commands.hpp>
#include <sca/runner/input_error.hpp>
#include <sca/runner/output_folder.hpp>
#include <sca/runner/summary.hpp>
#include <sca/runner/target_file.hpp>
#include <sca/runner/text_io.hpp>
#include <sca/runner/view.hpp>

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <fstream>

namespace sca::runner {

namespace fs = std::filesystem;

namespace {

struct RunSource {
  SummaryHeader head;
  TargetFile tf;
  std::string trace_path;
};

RunSource readRunSource(const std::string& dir) {
  const fs::path d(dir);
  RunSource s;
  const std::string summary_path = (d / "summary.json").string();
  s.trace_path = (d / "trace.csv").string();
  checkFolderComplete(dir);
  if (!fs::exists(summary_path) || !fs::exists(s.trace_path))
    throw InputError(dir + ": not a run folder (needs trace.csv and summary.json from `sca run`)");
  s.head = readSummaryHeader(summary_path);
  if (s.head.info.command != "run") throw InputError(summary_path + ":1:1: view needs the output of `sca run`");
  s.tf = readTargetFile(s.head.info.target_file);
  if (s.head.info.episode < 0 || s.head.info.episode >= static_cast<long>(s.tf.episodes.size()))
    throw InputError(summary_path + ":1:1: episode " + std::to_string(s.head.info.episode) + " is not in " +
                     s.head.info.target_file + " any more");
  return s;
}

}  // namespace

ViewRun loadViewRun(const std::string& dir) {
  RunSource s = readRunSource(dir);
  ViewRun r;
  r.label = s.head.config.controller;
  r.episode_name = s.head.info.episode_name;
  r.robot = std::move(s.tf.robot);
  r.config = s.head.config;
  r.trace = readTrace(s.trace_path);
  r.source = s.trace_path;
  r.obstacles = s.tf.episodes[static_cast<std::size_t>(s.head.info.episode)].obstacles;
  return r;
}

ViewRun rerunViewRun(const std::string& dir, const std::string& controller) {
  RunSource s = readRunSource(dir);
  checkControllerName(controller, "--compare");
  RunConfig cfg = s.head.config;
  cfg.controller = controller;
  const Episode& episode = s.tf.episodes[static_cast<std::size_t>(s.head.info.episode)];
  // The rerun goes through the same trace writer and reader as `sca run`, via
  // a temporary file in a fresh private folder (mkdtemp in $TMPDIR), so both
  // runs reach the page by one path.
  std::string tmpl = (fs::temp_directory_path() / "sca-view-XXXXXX").string();
  if (::mkdtemp(tmpl.data()) == nullptr)
    throw WriteError(tmpl + ": write failed: " + std::strerror(errno));
  struct RemoveAll {
    std::string dir;
    ~RemoveAll() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{tmpl};
  const std::string tmp = (fs::path(tmpl) / "trace.csv").string();
  ViewRun r;
  r.obstacles = episode.obstacles;
  {
    AtomicFile out(tmp);
    TraceCsvWriter sink(out.stream(), s.tf.robot);
    EpisodeRunner runner(s.tf.robot, cfg);
    runner.run(episode, &sink);
    out.commit();
  }
  r.trace = readTrace(tmp);
  r.label = controller + " (rerun)";
  r.episode_name = s.head.info.episode_name;
  r.robot = std::move(s.tf.robot);
  r.config = cfg;
  r.source = dir + " rerun with " + controller;
  return r;
}

int viewCommand(const ViewOptions& o, std::ostream& out) {
  if (o.dirs.empty() || o.dirs.size() > 2) throw InputError("sca view: give one or two run folders");
  if (!o.compare.empty() && o.dirs.size() != 1) throw InputError("--compare: only with one run folder");
  if (o.out.empty()) throw InputError("-o: the output file is required");
  if (o.max_frames < 2) throw InputError("--max-frames: must be at least 2");
  if (fs::is_directory(o.out)) throw InputError("-o: '" + o.out + "' is a folder");
  const std::string three = readThreeJs(o.three_js);  // before any work: a missing package fails fast
  {
    std::vector<std::string> inputs;
    for (const auto& d : o.dirs) {
      const RunSource s = readRunSource(d);
      inputs.insert(inputs.end(), {d, (fs::path(d) / "summary.json").string(), s.trace_path, s.head.info.target_file});
      inputs.insert(inputs.end(), s.tf.robot.files.begin(), s.tf.robot.files.end());
    }
    const char* env = std::getenv("SCA_THREE_JS");
    inputs.push_back(!o.three_js.empty() ? o.three_js : env && *env ? std::string(env) : std::string(kDefaultThreeJs));
    refuseInputAsOutput("-o", o.out, inputs);
  }

  std::vector<ViewRun> runs;
  for (const auto& d : o.dirs) runs.push_back(loadViewRun(d));
  if (!o.compare.empty()) {
    runs.push_back(rerunViewRun(o.dirs.front(), o.compare));
    // The rerun reads the target file as it is now: say so when its targets differ from the recorded run's.
    const TraceTable &a = runs.front().trace, &b = runs.back().trace;
    for (std::size_t c = 0; c < a.columns.size(); ++c) {
      if (a.columns[c].rfind("target_", 0) != 0 || a.rows() == 0 || b.rows() == 0) continue;
      const int cb = b.column(a.columns[c]);
      const double va = a.numbers[c].back(), vb = cb < 0 ? va : b.numbers[static_cast<std::size_t>(cb)].back();
      if (cb < 0 || (va != vb && !(std::isnan(va) && std::isnan(vb)))) {
        std::cerr << "sca view: warning: the rerun's " << a.columns[c] << " differs from " << runs.front().source
                  << ": the target file changed since the run\n";
        break;
      }
    }
  }
  std::string title = "sca view: " + runs.front().episode_name + " (" + runs.front().label;
  if (runs.size() > 1) title += " vs " + runs.back().label;
  title += ")";
  const std::string page = viewPage(viewSceneJson(runs, o.max_frames), three, title);
  const fs::path parent = fs::path(o.out).parent_path();
  if (!parent.empty()) fs::create_directories(parent);
  writeFileAtomic(o.out, page);
  out << "wrote " << o.out << " (" << page.size() / 1024 << " KiB)\n";
  return 0;
}

}  // namespace sca::runner
