// The files catalogue: how sca opens its inputs and writes its outputs, run
// through the real binary (SCA_BINARY) with a 30 s limit per run (a read that
// blocks fails the row instead of hanging ctest). Four groups of rows:
//   special  every input (target file, robot.yaml, URDF, sidecar, SRDF, mesh,
//            trace, summary, episodes.csv, study file, three.js) as a FIFO, a
//            device, a folder, a symlink to one, or past its size cap;
//   folder   output folders held by one command (lock), left incomplete by a
//            killed one (marker), planted symlinks under the output names;
//   overlap  an output that is one of the command's inputs (same path, via a
//            symlink or a hard link);
//   write    failed writes: a file-size limit (RLIMIT_FSIZE), /dev/full, a
//            read-only folder.
// Each row gives the exit code, exactly one line on stderr holding the
// expected text (none for rows that succeed), the files that must not exist
// afterwards, no temporary file left anywhere, and every input unchanged
// (the tree of inputs hashed before and after). SIGTERM and SIGKILL during a
// run are tests of their own at the end.
#include "../cli/cli_test_util.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;
using sca::testing::readText;
using sca::testing::writeText;

constexpr std::uintmax_t kMiB = std::uintmax_t{1} << 20;
constexpr int kAsRun = -1;  ///< a row's exit code: the one `sca run` gives on the good inputs

struct Proc {
  int code = -1;
  bool timed_out = false;
  std::string out, err;
};

struct RunLimits {
  long fsize = -1;  ///< RLIMIT_FSIZE in bytes for the child, -1: none
};

/// Runs sca with `args` in `dir`, killed (and failed) after 30 s.
Proc runSca(const fs::path& dir, const std::vector<std::string>& args, const RunLimits& lim = {}) {
  const fs::path o = dir / ".stdout", e = dir / ".stderr";
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    const int in = open("/dev/null", O_RDONLY);
    const int fo = open(o.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int fe = open(e.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(in, 0);
    dup2(fo, 1);
    dup2(fe, 2);
    if (chdir(dir.c_str()) != 0) _exit(126);
    if (lim.fsize >= 0) {
      signal(SIGXFSZ, SIG_IGN);
      struct rlimit rl {};
      rl.rlim_cur = rl.rlim_max = static_cast<rlim_t>(lim.fsize);
      setrlimit(RLIMIT_FSIZE, &rl);
    }
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(SCA_BINARY));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(SCA_BINARY, argv.data());
    _exit(127);
  }
  Proc p;
  int status = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    const pid_t w = waitpid(pid, &status, WNOHANG);
    if (w == pid) break;
    if (std::chrono::steady_clock::now() - t0 > std::chrono::seconds(30)) {
      kill(-pid, SIGKILL);
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      p.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  p.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  p.out = readText(o);
  p.err = readText(e);
  fs::remove(o);
  fs::remove(e);
  return p;
}

long countLines(const std::string& s) { return static_cast<long>(std::count(s.begin(), s.end(), '\n')); }

// ---- the inputs every row starts from ----

const char* kSrdf =
    "<?xml version=\"1.0\"?>\n<robot name=\"asimo\">\n"
    "  <disable_collisions link1=\"l_hand\" link2=\"r_hand\" reason=\"Never\"/>\n</robot>\n";
const char* kTarget =
    "robot: model\nduration: 0.5\nepisodes:\n"
    "  - name: a\n    targets:\n      - {t: 0.0, effector: l_hand, position: [0.3, 0.2, 0.9]}\n"
    "  - name: b\n    targets:\n      - {t: 0.0, effector: r_hand, position: [0.3, -0.2, 0.9]}\n";
const char* kStudy =
    "robots:\n  - {name: asimo, model: model}\ncontrollers: [none]\n"
    "sets:\n  - {random: 1, seeds: [1], duration: 0.2}\n";
const char* kThree = "/* a stand-in */ var THREE = {}; THREE.WebGLRenderer = function () {};\n";
const char* kMeshUrdf =
    "<?xml version=\"1.0\"?>\n<robot name=\"m\">\n"
    "  <link name=\"base\"><collision><geometry><mesh filename=\"box.stl\"/></geometry></collision></link>\n"
    "  <link name=\"arm\"><collision><origin xyz=\"0 0 0.5\"/><geometry><mesh filename=\"box.stl\"/></geometry>"
    "</collision></link>\n"
    "  <joint name=\"j\" type=\"revolute\"><parent link=\"base\"/><child link=\"arm\"/><origin xyz=\"0 0 0.3\"/>"
    "<axis xyz=\"0 1 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n</robot>\n";

std::string boxStl() {
  // A 0.1 m cube, 12 facets.
  const double v[8][3] = {{0, 0, 0}, {.1, 0, 0}, {.1, .1, 0}, {0, .1, 0}, {0, 0, .1}, {.1, 0, .1}, {.1, .1, .1}, {0, .1, .1}};
  const int f[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                        {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  std::string s = "solid box\n";
  for (const auto& t : f) {
    s += "facet normal 0 0 0\nouter loop\n";
    for (int i : t)
      s += "vertex " + std::to_string(v[i][0]) + " " + std::to_string(v[i][1]) + " " + std::to_string(v[i][2]) + "\n";
    s += "endloop\nendfacet\n";
  }
  return s + "endsolid box\n";
}

/// Builds once: in/ (model, target file, a run folder, two shard folders, a
/// study file, a stand-in three.js, a URDF with meshes) from real sca runs.
class Golden {
 public:
  static Golden& get() {
    static Golden g;
    return g;
  }
  const fs::path& dir() const { return dir_; }
  std::string problem;  ///< why building failed, empty when fine
  int run_code = -1;    ///< exit code of `sca run` on the target file

 private:
  Golden() {
    std::random_device rd;
    dir_ = fs::temp_directory_path() / ("sca-files-golden-" + std::to_string(rd()));
    const fs::path in = dir_ / "in";
    fs::create_directories(in / "model");
    const fs::path asimo = fs::path(SCA_SOURCE_DIR) / "models" / "asimo";
    for (const char* f : {"robot.yaml", "asimo.urdf", "asimo.collision.yaml"}) fs::copy_file(asimo / f, in / "model" / f);
    writeText(in / "model" / "robot.yaml", readText(in / "model" / "robot.yaml") + "srdf: asimo.srdf\n");
    writeText(in / "model" / "asimo.srdf", kSrdf);
    writeText(in / "target.yaml", kTarget);
    writeText(in / "study.yaml", kStudy);
    writeText(in / "three.js", kThree);
    writeText(in / "mesh.urdf", kMeshUrdf);
    writeText(in / "box.stl", boxStl());
    writeText(in / "victim.txt", "a file no command may touch\n");
    const Proc r = runSca(in, {"run", "target.yaml", "--out", "run0"});
    run_code = r.code;
    if (r.code > 1) problem += "run: " + r.err;
    for (const char* k : {"0", "1"}) {
      const Proc b = runSca(in, {"batch", "target.yaml", "--shard", std::string(k) + "/2", "-q", "--out", std::string("s") + k});
      if (b.code > 1) problem += "batch: " + b.err;
    }
  }
  ~Golden() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path dir_;
};

// ---- hostile setups ----

void replaceWithFifo(const fs::path& p) {
  fs::remove_all(p);
  ASSERT_EQ(mkfifo(p.c_str(), 0644), 0) << p;
}
void replaceWithLink(const fs::path& p, const fs::path& target) {
  fs::remove_all(p);
  fs::create_symlink(target, p);
}
void replaceWithFolder(const fs::path& p) {
  fs::remove_all(p);
  fs::create_directories(p);
}
void growSparse(const fs::path& p, std::uintmax_t bytes) { fs::resize_file(p, bytes); }

using Setup = std::function<void(const fs::path& s)>;

Setup fifo(const std::string& rel) {
  return [rel](const fs::path& s) { replaceWithFifo(s / rel); };
}
Setup linkTo(const std::string& rel, const std::string& target) {
  return [rel, target](const fs::path& s) { replaceWithLink(s / rel, target[0] == '/' ? fs::path(target) : s / target); };
}
Setup fifoViaLink(const std::string& rel) {
  return [rel](const fs::path& s) {
    replaceWithFifo(s / "in" / "pipe");
    replaceWithLink(s / rel, s / "in" / "pipe");
  };
}
Setup folder(const std::string& rel) {
  return [rel](const fs::path& s) { replaceWithFolder(s / rel); };
}
Setup huge(const std::string& rel, std::uintmax_t bytes) {
  return [rel, bytes](const fs::path& s) { growSparse(s / rel, bytes); };
}
/// An output folder `dir` whose entry `name` is a symlink (or a hard link) to `target`.
Setup plantLink(const std::string& dir, const std::string& name, const std::string& target, bool hard = false) {
  return [=](const fs::path& s) {
    fs::create_directories(s / dir);
    if (hard)
      fs::create_hard_link(s / target, s / dir / name);
    else
      fs::create_symlink(s / target, s / dir / name);
  };
}
Setup marker(const std::string& dir) {
  return [dir](const fs::path& s) { writeText(s / dir / ".sca-incomplete", "killed\n"); };
}
Setup readOnly(const std::string& dir) {
  return [dir](const fs::path& s) {
    fs::create_directories(s / dir);
    fs::permissions(s / dir, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                                 fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
  };
}

struct Row {
  std::string name;
  std::string group;  ///< special, folder, overlap, write
  Setup setup;
  std::vector<std::string> args;  ///< run in the row's folder (paths relative to it)
  int code = 0;
  std::string message;             ///< substring of the one stderr line; empty: stderr must be empty
  std::vector<std::string> absent;  ///< paths that must not exist afterwards
  long fsize = -1;                  ///< RLIMIT_FSIZE for the child
  std::string locked;               ///< folder whose lock the test holds while sca runs
  bool read_only = false;           ///< the row needs a read-only folder (RLIMIT_FSIZE instead when root)
};

std::ostream& operator<<(std::ostream& os, const Row& r) { return os << r.name; }

Row mk(std::string name, std::string group, Setup setup, std::vector<std::string> args, int code, std::string message,
       std::vector<std::string> absent) {
  Row r;
  r.name = std::move(name);
  r.group = std::move(group);
  r.setup = std::move(setup);
  r.args = std::move(args);
  r.code = code;
  r.message = std::move(message);
  r.absent = std::move(absent);
  return r;
}

std::vector<Row> rows() {
  std::vector<Row> v;
  const std::vector<std::string> kRun = {"run", "in/target.yaml", "--out", "out"};
  const std::vector<std::string> kBatch = {"batch", "in/target.yaml", "-q", "--out", "out"};
  const std::vector<std::string> kRobot = {"batch", "--robot", "in/model", "--random", "1", "-q", "--out", "out"};
  const std::vector<std::string> kPlot = {"plot", "in/run0", "-o", "out"};
  const std::vector<std::string> kView = {"view", "in/run0", "--three", "in/three.js", "-o", "out.html"};
  const std::vector<std::string> kMerge = {"merge", "in/s0", "in/s1", "--out", "out"};
  const std::vector<std::string> kSweep = {"sweep", "in/study.yaml", "-q", "--out", "out"};
  const std::vector<std::string> kFit = {"fit", "in/mesh.urdf", "-o", "m.collision.yaml"};
  const std::vector<std::string> kCompare = {"compare-distance", "--robot", "in/model", "--samples", "10",
                                             "--trace", "in/run0/trace.csv", "--json", "out.json"};
  const std::string fifo_msg = "not a regular file (fifo)", dev_msg = "not a regular file (character device)",
                    dir_msg = "not a regular file (folder)";
  auto special = [&](const std::string& name, Setup s, std::vector<std::string> args, const std::string& msg,
                     std::vector<std::string> absent) {
    v.push_back(mk(name, "special", std::move(s), std::move(args), 2, msg, std::move(absent)));
  };
  const std::vector<std::string> no_out = {"out", "out.html", "out.json", "m.collision.yaml"};

  // -- special files: every input --
  special("target_fifo", fifo("in/target.yaml"), kRun, "in/target.yaml: " + fifo_msg, no_out);
  special("target_dev_zero", linkTo("in/target.yaml", "/dev/zero"), kRun, dev_msg, no_out);
  special("target_dev_null", linkTo("in/target.yaml", "/dev/null"), kBatch, dev_msg, no_out);
  special("target_folder", folder("in/target.yaml"), kRun, dir_msg, no_out);
  special("target_link_to_fifo", fifoViaLink("in/target.yaml"), kBatch, fifo_msg, no_out);
  special("target_too_large", huge("in/target.yaml", 16 * kMiB + 1), kRun, "larger than the 16 MB limit for a target file", no_out);
  special("manifest_fifo", fifo("in/model/robot.yaml"), kRobot, "robot.yaml: " + fifo_msg, no_out);
  special("manifest_dev_zero", linkTo("in/model/robot.yaml", "/dev/zero"), kRun, dev_msg, no_out);
  special("manifest_link_to_fifo", fifoViaLink("in/model/robot.yaml"), kRun, fifo_msg, no_out);
  special("manifest_too_large", huge("in/model/robot.yaml", 1 * kMiB + 1), kRobot, "larger than the 1 MB limit for a robot.yaml", no_out);
  special("urdf_fifo", fifo("in/model/asimo.urdf"), kRun, "asimo.urdf: " + fifo_msg, no_out);
  special("urdf_dev_zero", linkTo("in/model/asimo.urdf", "/dev/zero"), kRobot, dev_msg, no_out);
  special("urdf_folder", folder("in/model/asimo.urdf"), kRun, dir_msg, no_out);
  special("urdf_too_large", huge("in/model/asimo.urdf", 16 * kMiB + 1), kRun, "larger than the 16 MB limit for a URDF", no_out);
  special("sidecar_fifo", fifo("in/model/asimo.collision.yaml"), kRun, "asimo.collision.yaml: " + fifo_msg, no_out);
  special("sidecar_dev_zero", linkTo("in/model/asimo.collision.yaml", "/dev/zero"), kRobot, dev_msg, no_out);
  special("sidecar_too_large", huge("in/model/asimo.collision.yaml", 16 * kMiB + 1), kRun, "larger than the 16 MB limit for a collision sidecar", no_out);
  special("srdf_fifo", fifo("in/model/asimo.srdf"), kRun, "asimo.srdf: " + fifo_msg, no_out);
  special("srdf_dev_zero", linkTo("in/model/asimo.srdf", "/dev/zero"), kRobot, dev_msg, no_out);
  special("srdf_too_large", huge("in/model/asimo.srdf", 16 * kMiB + 1), kRun, "larger than the 16 MB limit for an SRDF", no_out);
  special("trace_fifo_plot", fifo("in/run0/trace.csv"), kPlot, "trace.csv: " + fifo_msg, no_out);
  special("trace_dev_zero_view", linkTo("in/run0/trace.csv", "/dev/zero"), kView, dev_msg, no_out);
  special("trace_too_large", huge("in/run0/trace.csv", 256 * kMiB + 1), kPlot, "larger than the 256 MB limit for a trace", no_out);
  special("trace_fifo_compare", fifo("in/run0/trace.csv"), kCompare, fifo_msg, no_out);
  special("summary_fifo_plot", fifo("in/run0/summary.json"), kPlot, "summary.json: " + fifo_msg, no_out);
  special("summary_dev_zero_merge", linkTo("in/s1/summary.json", "/dev/zero"), kMerge, dev_msg, no_out);
  special("summary_too_large_view", huge("in/run0/summary.json", 16 * kMiB + 1), kView, "larger than the 16 MB limit for a summary", no_out);
  special("episodes_fifo_merge", fifo("in/s0/episodes.csv"), kMerge, "episodes.csv: " + fifo_msg, no_out);
  special("episodes_dev_zero_merge", linkTo("in/s1/episodes.csv", "/dev/zero"), kMerge, dev_msg, no_out);
  special("study_fifo", fifo("in/study.yaml"), kSweep, "study.yaml: " + fifo_msg, no_out);
  special("study_dev_zero", linkTo("in/study.yaml", "/dev/zero"), kSweep, dev_msg, no_out);
  special("study_too_large", huge("in/study.yaml", 1 * kMiB + 1), kSweep, "larger than the 1 MB limit for a study file", no_out);
  special("three_js_fifo", fifo("in/three.js"), kView, "three.js: " + fifo_msg, no_out);
  special("three_js_dev_zero", linkTo("in/three.js", "/dev/zero"), kView, dev_msg, no_out);
  special("three_js_too_large", huge("in/three.js", 16 * kMiB + 1), kView, "larger than the 16 MB limit for three.js", no_out);
  special("fit_urdf_fifo", fifo("in/mesh.urdf"), kFit, "mesh.urdf: " + fifo_msg, no_out);
  special("fit_urdf_dev_zero", linkTo("in/mesh.urdf", "/dev/zero"), kFit, dev_msg, no_out);
  special("mesh_fifo", fifo("in/box.stl"), kFit, "box.stl: " + fifo_msg, no_out);
  special("mesh_dev_zero", linkTo("in/box.stl", "/dev/zero"), kFit, dev_msg, no_out);
  special("mesh_folder", folder("in/box.stl"), kFit, dir_msg, no_out);
  special("mesh_too_large", huge("in/box.stl", 256 * kMiB + 1), kFit, "larger than the 256 MB limit for a mesh", no_out);

  // -- output folders: lock, incomplete marker, planted symlinks --
  auto folderRow = [&](const std::string& name, Setup s, std::vector<std::string> args, int code,
                       const std::string& msg, std::vector<std::string> absent, const std::string& locked = "") {
    Row r = mk(name, "folder", std::move(s), std::move(args), code, msg, std::move(absent));
    r.locked = locked;
    v.push_back(r);
  };
  const std::string busy = "another sca command is writing into this folder";
  auto mkOut = [](const fs::path& s) { fs::create_directories(s / "out"); };
  folderRow("lock_held_run", mkOut, kRun, 2, busy, {"out/trace.csv", "out/summary.json", "out/.sca-incomplete"}, "out");
  folderRow("lock_held_batch", mkOut, kBatch, 2, busy, {"out/episodes.csv", "out/summary.json"}, "out");
  folderRow("lock_held_merge", mkOut, kMerge, 2, busy, {"out/episodes.csv", "out/summary.json"}, "out");
  folderRow("lock_held_sweep", mkOut, kSweep, 2, busy, {"out/study.csv", "out/runs"}, "out");
  folderRow("lock_held_keeps_previous_outputs",
            [](const fs::path& s) { fs::copy(s / "in" / "s0", s / "out", fs::copy_options::recursive); }, kBatch, 2,
            busy, {"out/.sca-incomplete"}, "out");
  folderRow("incomplete_run_plot", marker("in/run0"), kPlot, 2, "in/run0: incomplete", {"out"});
  folderRow("incomplete_run_view", marker("in/run0"), kView, 2, "in/run0: incomplete", {"out.html"});
  folderRow("incomplete_shard_merge", marker("in/s1"), kMerge, 2, "in/s1: incomplete", {"out"});
  folderRow("planted_symlink_summary_replaced", plantLink("out", "summary.json", "in/victim.txt"), kRun, kAsRun, "", {});
  folderRow("planted_symlink_trace_replaced", plantLink("out", "trace.csv", "in/victim.txt"), kRun, kAsRun, "", {});
  folderRow("planted_symlink_marker_replaced", plantLink("out", ".sca-incomplete", "in/victim.txt"), kRun, kAsRun, "", {"out/.sca-incomplete"});
  folderRow("planted_symlink_lock_refused", plantLink("out", ".sca.lock", "in/victim.txt"), kBatch, 3,
            ".sca.lock: write failed: Too many levels of symbolic links", {"out/episodes.csv", "out/summary.json"});
  folderRow("planted_symlink_page_replaced", [](const fs::path& s) { fs::create_symlink(s / "in" / "victim.txt", s / "out.html"); },
            kView, 0, "", {});

  // -- an output that is an input --
  auto overlap = [&](const std::string& name, Setup s, std::vector<std::string> args, const std::string& msg,
                     std::vector<std::string> absent) {
    v.push_back(mk(name, "overlap", std::move(s), std::move(args), 2, msg, std::move(absent)));
  };
  const std::string is_input = "is an input of this command", overwrites = "an input of this command";
  auto none = [](const fs::path&) {};
  overlap("run_out_is_model_folder", none, {"run", "in/target.yaml", "--out", "in/model"}, is_input, {"in/model/trace.csv"});
  overlap("run_summary_links_to_target", plantLink("out", "summary.json", "in/target.yaml"), kRun, overwrites, {"out/trace.csv"});
  overlap("run_trace_hard_link_to_urdf", plantLink("out", "trace.csv", "in/model/asimo.urdf", true), kRun, overwrites, {"out/summary.json"});
  overlap("run_summary_hard_link_to_srdf", plantLink("out", "summary.json", "in/model/asimo.srdf", true), kRun, overwrites, {"out/trace.csv"});
  overlap("batch_out_is_model_folder", none, {"batch", "--robot", "in/model", "--random", "1", "-q", "--out", "in/model"}, is_input, {"in/model/episodes.csv"});
  overlap("batch_rows_link_to_target", plantLink("out", "episodes.csv", "in/target.yaml"), kBatch, overwrites, {"out/summary.json"});
  overlap("batch_summary_hard_link_to_manifest", plantLink("out", "summary.json", "in/model/robot.yaml", true), kRobot, overwrites, {"out/episodes.csv"});
  overlap("merge_rows_hard_link_to_shard", plantLink("out", "episodes.csv", "in/s0/episodes.csv", true), kMerge, overwrites, {"out/summary.json"});
  overlap("merge_summary_links_to_shard", plantLink("out", "summary.json", "in/s1/summary.json"), kMerge, overwrites, {"out/episodes.csv"});
  overlap("view_out_is_trace", none, {"view", "in/run0", "--three", "in/three.js", "-o", "in/run0/trace.csv"}, is_input, {});
  overlap("view_out_is_target", none, {"view", "in/run0", "--three", "in/three.js", "-o", "in/target.yaml"}, is_input, {});
  overlap("view_out_is_three_js", none, {"view", "in/run0", "--three", "in/three.js", "-o", "in/three.js"}, is_input, {});
  overlap("view_out_links_to_urdf", [](const fs::path& s) { fs::create_symlink(s / "in/model/asimo.urdf", s / "out.html"); }, kView, is_input, {});
  overlap("view_out_hard_link_to_summary", [](const fs::path& s) { fs::create_hard_link(s / "in/run0/summary.json", s / "out.html"); }, kView, is_input, {});
  overlap("plot_figure_links_to_target", plantLink("out", "fig6a_xy.svg", "in/target.yaml"), kPlot, overwrites, {"out/fig6b_time.svg", "out/joints_time.svg"});
  overlap("compare_json_is_manifest", none, {"compare-distance", "--robot", "in/model", "--samples", "10", "--json", "in/model/robot.yaml"}, is_input, {});
  overlap("compare_json_is_trace", none, {"compare-distance", "--robot", "in/model", "--samples", "10", "--trace", "in/run0/trace.csv", "--json", "in/run0/trace.csv"}, is_input, {});
  overlap("compare_json_links_to_sidecar", [](const fs::path& s) { fs::create_symlink(s / "in/model/asimo.collision.yaml", s / "out.json"); },
          {"compare-distance", "--robot", "in/model", "--samples", "10", "--json", "out.json"}, is_input, {});
  overlap("bench_json_is_manifest", none, {"bench", "--robot", "in/model", "--samples", "10", "--json", "in/model/robot.yaml"}, is_input, {});
  overlap("bench_obstacles_json_links_to_urdf", [](const fs::path& s) { fs::create_symlink(s / "in/model/asimo.urdf", s / "out.json"); },
          {"bench", "--robot", "in/model", "--obstacles", "100", "--no-scaling", "--moving", "0", "--samples", "20", "--json", "out.json"}, is_input, {});
  overlap("fit_out_is_urdf", none, {"fit", "in/mesh.urdf", "-o", "in/mesh.urdf"}, is_input, {});
  overlap("fit_out_hard_link_to_urdf", [](const fs::path& s) { fs::create_hard_link(s / "in/mesh.urdf", s / "hard.yaml"); },
          {"fit", "in/mesh.urdf", "-o", "hard.yaml"}, is_input, {});
  overlap("fit_manifest_links_to_urdf", plantLink("out", "robot.yaml", "in/mesh.urdf"),
          {"fit", "in/mesh.urdf", "--manifest", "-o", "out/m.collision.yaml"}, is_input, {"out/m.collision.yaml"});
  overlap("pairs_out_is_urdf", none, {"pairs", "in/model", "--samples", "10", "-o", "in/model/asimo.urdf"}, is_input, {});
  overlap("pairs_out_is_manifest", none, {"pairs", "in/model", "--samples", "10", "-o", "in/model/robot.yaml"}, is_input, {});
  overlap("model_svg_is_sidecar", none, {"model", "in/model", "--svg", "in/model/asimo.collision.yaml"}, is_input, {});
  overlap("sweep_table_links_to_study", plantLink("out", "study.csv", "in/study.yaml"), kSweep, overwrites, {"out/runs"});
  overlap("sweep_out_is_model_folder", none, {"sweep", "in/study.yaml", "-q", "--out", "in/model"}, is_input, {"in/model/runs"});

  // -- failed writes: exit 3, nothing under the final names --
  auto write = [&](const std::string& name, Setup s, std::vector<std::string> args, const std::string& msg,
                   std::vector<std::string> absent, long fsize) {
    Row r = mk(name, "write", std::move(s), std::move(args), 3, msg, std::move(absent));
    r.fsize = fsize;
    v.push_back(r);
  };
  const std::string too_large = "write failed: File too large", full = "write failed: No space left on device";
  write("fsize_run_trace", none, kRun, "out/trace.csv: " + too_large, {"out/trace.csv", "out/summary.json"}, 2000);
  write("fsize_batch", none, kBatch, too_large, {"out/summary.json"}, 1000);
  write("fsize_merge", none, kMerge, too_large, {"out/summary.json"}, 1000);
  write("fsize_sweep", none, kSweep, too_large, {"out/study.csv"}, 1000);
  write("fsize_view", none, kView, "out.html: " + too_large, {"out.html"}, 1000);
  write("fsize_plot", none, kPlot, too_large, {"out/fig6a_xy.svg", "out/fig6b_time.svg", "out/joints_time.svg"}, 1000);
  write("fsize_compare_json", none, {"compare-distance", "--robot", "in/model", "--samples", "10", "--json", "out.json"}, "out.json: " + too_large, {"out.json"}, 100);
  write("fsize_fit", none, kFit, "m.collision.yaml: " + too_large, {"m.collision.yaml"}, 100);
  write("fsize_pairs", none, {"pairs", "in/model", "--samples", "10", "-o", "out.srdf"}, "out.srdf: " + too_large, {"out.srdf"}, 100);
  write("fsize_model_svg", none, {"model", "in/model", "--svg", "out.svg"}, "out.svg: " + too_large, {"out.svg"}, 100);
  write("dev_full_view", none, {"view", "in/run0", "--three", "in/three.js", "-o", "/dev/full"}, "/dev/full: " + full, {}, -1);
  write("dev_full_compare_json", none, {"compare-distance", "--robot", "in/model", "--samples", "10", "--json", "/dev/full"}, "/dev/full: " + full, {}, -1);
  write("dev_full_bench_obstacles_json", none, {"bench", "--robot", "in/model", "--obstacles", "100", "--no-scaling", "--moving", "0", "--samples", "20", "--json", "/dev/full"}, "/dev/full: " + full, {}, -1);
  write("dev_full_model_svg", none, {"model", "in/model", "--svg", "/dev/full"}, "/dev/full: " + full, {}, -1);
  write("dev_full_pairs", none, {"pairs", "in/model", "--samples", "10", "-o", "/dev/full"}, "/dev/full: " + full, {}, -1);
  write("fifo_output_without_reader", [](const fs::path& s) { replaceWithFifo(s / "out.svg"); },
        {"model", "in/model", "--svg", "out.svg"}, "out.svg: write failed: No such device or address", {}, -1);
  for (const char* cmd : {"run", "view"}) {
    Row r = mk(std::string("read_only_folder_") + cmd, "write", readOnly("ro"),
          cmd == std::string("run") ? std::vector<std::string>{"run", "in/target.yaml", "--out", "ro/out"}
                                    : std::vector<std::string>{"view", "in/run0", "--three", "in/three.js", "-o", "ro/out.html"},
          3, "write failed", {"ro/out/trace.csv", "ro/out.html"});
    r.read_only = true;
    v.push_back(r);
  }
  return v;
}

/// What every input looks like: content of regular files, kind of the others.
std::map<std::string, std::string> snapshot(const fs::path& in) {
  std::map<std::string, std::string> m;
  for (auto it = fs::recursive_directory_iterator(in); it != fs::recursive_directory_iterator(); ++it) {
    const fs::path& p = it->path();
    const auto st = fs::symlink_status(p);
    const std::string key = fs::relative(p, in).string();
    if (fs::is_symlink(st)) {
      m[key] = "link " + fs::read_symlink(p).string();
    } else if (fs::is_regular_file(st)) {
      const std::uintmax_t n = fs::file_size(p);
      // Sparse files past a cap are compared by size (their content is zeros).
      m[key] = n > 4 * kMiB ? "sparse " + std::to_string(n) : std::to_string(std::hash<std::string>{}(readText(p)));
    } else {
      m[key] = "type " + std::to_string(static_cast<int>(st.type()));
    }
  }
  return m;
}

/// Temporary files a writer left: dot files other than the lock and the marker.
std::vector<std::string> leftovers(const fs::path& s) {
  std::vector<std::string> v;
  for (auto it = fs::recursive_directory_iterator(s); it != fs::recursive_directory_iterator(); ++it) {
    const std::string n = it->path().filename().string();
    if (n.size() > 1 && n[0] == '.' && n != ".sca.lock" && n != ".sca-incomplete" && n != ".stdout" && n != ".stderr")
      v.push_back(it->path().string());
  }
  return v;
}

/// A copy of the good inputs in `dst`/in, the summaries naming the copy's files.
void copyInputs(const fs::path& dst) {
  const fs::path from = Golden::get().dir() / "in", to = dst / "in";
  fs::copy(from, to, fs::copy_options::recursive | fs::copy_options::copy_symlinks);
  for (const char* d : {"run0", "s0", "s1"}) {
    std::string text = readText(to / d / "summary.json");
    for (std::size_t at; (at = text.find(from.string())) != std::string::npos;) text.replace(at, from.string().size(), to.string());
    writeText(to / d / "summary.json", text);
  }
}

class FilesCatalogue : public ::testing::TestWithParam<Row> {
 protected:
  void SetUp() override {
    ASSERT_TRUE(Golden::get().problem.empty()) << Golden::get().problem;
    std::random_device rd;
    s_ = fs::temp_directory_path() / ("sca-files-" + GetParam().name + "-" + std::to_string(rd()));
    fs::create_directories(s_);
    copyInputs(s_);
  }
  void TearDown() override {
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(s_, ec); it != fs::recursive_directory_iterator(); ++it)
      if (it->is_directory(ec) && !it->is_symlink(ec)) fs::permissions(it->path(), fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(s_, ec);
  }
  fs::path s_;
};

TEST(FilesCatalogueSetup, InputsAreGoodAndRowsCoverEveryGroup) {
  ASSERT_TRUE(Golden::get().problem.empty()) << Golden::get().problem;
  // The mesh URDF of the fit rows fits as it is.
  const Proc f = runSca(Golden::get().dir(), {"fit", "in/mesh.urdf", "-o", "fit.collision.yaml"});
  EXPECT_EQ(f.code, 0) << f.err << f.out;
  fs::remove(Golden::get().dir() / "fit.collision.yaml");
  std::map<std::string, int> n;
  for (const Row& r : rows()) ++n[r.group];
  EXPECT_GE(n["special"], 30);
  EXPECT_GE(n["folder"], 10);
  EXPECT_GE(n["overlap"], 20);
  EXPECT_GE(n["write"], 12);
  EXPECT_GE(rows().size(), 50u);
}

TEST_P(FilesCatalogue, RefusedOrWrittenWholeInputsUnchanged) {
  const Row& row = GetParam();
  row.setup(s_);
  RunLimits lim;
  lim.fsize = row.fsize;
  if (row.read_only && geteuid() == 0) lim.fsize = 1000;  // root writes into a read-only folder: a size limit instead
  int lock_fd = -1;
  if (!row.locked.empty()) {
    lock_fd = open((s_ / row.locked / ".sca.lock").c_str(), O_RDWR | O_CREAT, 0644);
    ASSERT_GE(lock_fd, 0);
    ASSERT_EQ(flock(lock_fd, LOCK_EX | LOCK_NB), 0);
  }
  const auto before = snapshot(s_ / "in");
  const auto outside_before = fs::exists(s_ / "out") ? snapshot(s_ / "out") : std::map<std::string, std::string>{};
  const Proc p = runSca(s_, row.args, lim);
  if (lock_fd >= 0) close(lock_fd);
  ASSERT_FALSE(p.timed_out) << "sca did not finish within 30 s (a blocking read or write?)";
  EXPECT_EQ(p.code, row.code == kAsRun ? Golden::get().run_code : row.code) << p.err;
  if (row.message.empty()) {
    EXPECT_TRUE(p.err.empty()) << p.err;
  } else {
    EXPECT_EQ(countLines(p.err), 1) << "not one line: " << p.err;
    EXPECT_NE(p.err.find(row.message), std::string::npos) << "expected '" << row.message << "' in: " << p.err;
  }
  for (const std::string& a : row.absent) EXPECT_FALSE(fs::exists(fs::symlink_status(s_ / a))) << a << " was written";
  EXPECT_EQ(snapshot(s_ / "in"), before) << "an input changed";
  EXPECT_TRUE(leftovers(s_).empty()) << "temporary file left: " << leftovers(s_).front();
  if (!row.locked.empty() && fs::exists(s_ / "out")) {
    EXPECT_EQ(snapshot(s_ / "out"), outside_before) << "a refused command changed the locked folder";
  }
  // A planted symlink under an output's name is replaced, never written through.
  for (const char* name : {"out/summary.json", "out/trace.csv", "out.html"}) {
    if (row.group == "folder" && row.code < 2 && fs::exists(s_ / name)) {
      EXPECT_FALSE(fs::is_symlink(s_ / name)) << name << " still a symlink";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Catalogue, FilesCatalogue, ::testing::ValuesIn(rows()),
                         [](const ::testing::TestParamInfo<Row>& i) { return i.param.name; });

// ---- signals ----

/// Starts sca in `dir` (not waited for).
pid_t spawn(const fs::path& dir, const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int in = open("/dev/null", O_RDONLY);
    const int fo = open((dir / ".stdout").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int fe = open((dir / ".stderr").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(in, 0);
    dup2(fo, 1);
    dup2(fe, 2);
    if (chdir(dir.c_str()) != 0) _exit(126);
    std::vector<char*> argv{const_cast<char*>(SCA_BINARY)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(SCA_BINARY, argv.data());
    _exit(127);
  }
  return pid;
}

/// Waits until a temporary file named .NAME.* in `out` has at least `bytes`.
bool waitForTemporary(const fs::path& out, const std::string& name, std::uintmax_t bytes) {
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60)) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(out, ec))
      if (e.path().filename().string().rfind("." + name + ".", 0) == 0 && fs::file_size(e.path(), ec) >= bytes) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

int waitExit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

class FilesSignals : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(Golden::get().problem.empty()) << Golden::get().problem;
    std::random_device rd;
    s_ = fs::temp_directory_path() / ("sca-files-signals-" + std::to_string(rd()));
    fs::create_directories(s_);
    copyInputs(s_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(s_, ec);
  }
  fs::path s_;
};

TEST_F(FilesSignals, SigtermDuringBatchKeepsFinishedRowsAndMarksSummaryInterrupted) {
  const pid_t pid = spawn(s_, {"batch", "--robot", "in/model", "--random", "100000", "--duration", "0.5", "--threads",
                               "1", "-q", "--out", "out"});
  ASSERT_TRUE(waitForTemporary(s_ / "out", "episodes.csv", 1)) << readText(s_ / ".stderr");
  ASSERT_EQ(kill(pid, SIGTERM), 0);
  EXPECT_EQ(waitExit(pid), 143) << readText(s_ / ".stderr");
  const std::string summary = readText(s_ / "out" / "summary.json");
  EXPECT_NE(summary.find("\"interrupted\": true"), std::string::npos) << summary;
  EXPECT_TRUE(fs::exists(s_ / "out" / "episodes.csv"));
  EXPECT_FALSE(fs::exists(s_ / "out" / ".sca-incomplete")) << "an interrupted batch still finishes its outputs";
  EXPECT_TRUE(leftovers(s_).empty());
}

TEST_F(FilesSignals, SigtermDuringRunKeepsTheTraceAndMarksSummaryInterrupted) {
  // One unreachable target: the episode runs its whole (long) duration.
  writeText(s_ / "in" / "long.yaml", "robot: model\nduration: 3000\nepisodes:\n  - name: far\n    targets:\n"
                                      "      - {t: 0.0, effector: l_hand, position: [3.0, 0.2, 0.9]}\n");
  const pid_t pid = spawn(s_, {"run", "in/long.yaml", "--out", "out"});
  ASSERT_TRUE(waitForTemporary(s_ / "out", "trace.csv", 8192)) << readText(s_ / ".stderr");
  ASSERT_EQ(kill(pid, SIGTERM), 0);
  EXPECT_EQ(waitExit(pid), 143) << readText(s_ / ".stderr");
  const std::string summary = readText(s_ / "out" / "summary.json");
  EXPECT_NE(summary.find("\"interrupted\": true"), std::string::npos) << summary;
  EXPECT_GE(fs::file_size(s_ / "out" / "trace.csv"), 8192u);
  EXPECT_EQ(countLines(readText(s_ / ".stderr")), 1) << readText(s_ / ".stderr");
}

TEST_F(FilesSignals, SigkillLeavesAFolderThatMergeAndViewRefuseAndARerunCompletes) {
  // The folder of a batch killed while it works.
  const pid_t slow = spawn(s_, {"batch", "--robot", "in/model", "--random", "100000", "--threads", "1", "-q",
                                "--out", "killed"});
  ASSERT_TRUE(waitForTemporary(s_ / "killed", "episodes.csv", 0)) << readText(s_ / ".stderr");
  ASSERT_EQ(kill(slow, SIGKILL), 0);
  EXPECT_EQ(waitExit(slow), 128 + SIGKILL);
  EXPECT_TRUE(fs::exists(s_ / "killed" / ".sca-incomplete"));
  // Even with a summary and rows of an earlier run planted beside the marker, the folder is refused.
  fs::copy_file(s_ / "in" / "s0" / "summary.json", s_ / "killed" / "summary.json");
  fs::copy_file(s_ / "in" / "s0" / "episodes.csv", s_ / "killed" / "episodes.csv");
  const Proc m = runSca(s_, {"merge", "killed", "in/s1", "--out", "merged"});
  EXPECT_EQ(m.code, 2) << m.err;
  EXPECT_NE(m.err.find("killed: incomplete"), std::string::npos) << m.err;
  EXPECT_FALSE(fs::exists(s_ / "merged"));
  // The lock died with the process: a rerun into the folder completes and clears the marker.
  const Proc again = runSca(s_, {"batch", "in/target.yaml", "--shard", "0/2", "-q", "--out", "killed"});
  EXPECT_LE(again.code, 1) << again.err;
  EXPECT_FALSE(fs::exists(s_ / "killed" / ".sca-incomplete"));
  const Proc m2 = runSca(s_, {"merge", "killed", "in/s1", "--out", "merged"});
  EXPECT_LE(m2.code, 1) << m2.err;
}

}  // namespace
