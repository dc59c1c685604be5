// sca: the command-line driver. Only flag parsing lives here; the commands are
// in sca_runner (cli/commands/cmd_*.cpp). Exit codes: 0 success, 1 the run finished
// with safety failures, 2 bad input (one line on stderr, nothing written), 3 a
// write failed (one line on stderr, nothing left under the output's name),
// 130 / 143 stopped by SIGINT / SIGTERM (the finished part kept, marked interrupted).
#include <sca/collision/backend.hpp>
#include <sca/runner/bench_command.hpp>
#include <sca/runner/cmd_realrobot.hpp>
#include <sca/runner/commands.hpp>
#include <sca/runner/input_error.hpp>
#include <sca/runner/sweep.hpp>
#include <sca/runner/text_io.hpp>
#include <sca/runner/view.hpp>

#include <CLI/CLI.hpp>

#include <csignal>
#include <functional>
#include <iostream>
#include <memory>
#include <string>

using namespace sca::runner;

namespace {

// One function per subcommand: its options, and the action its callback sets.
// The options live in a shared_ptr the callbacks hold (as addFitCommand's do).
using Action = std::function<int()>;

/// "distance backend (ssl|fcl|...; ssl-LEVEL forces ssl's SIMD width)"
std::string backendHelp() {
  std::string backend_names;  // "ssl|fcl|ssl-scalar|..." (collision::backendNames())
  for (const std::string& n : sca::collision::backendNames()) backend_names += (backend_names.empty() ? "" : "|") + n;
  return "distance backend (" + backend_names + "; ssl-LEVEL forces ssl's SIMD width)";
}

/// --seed: a whole number in [0, 2^64 - 1], digits only. CLI11 alone would
/// wrap -1 to 2^64 - 1 and saturate 2^64 and above to 2^64 - 1.
CLI::Validator seedValidator() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        const std::string why = "must be a whole number in [0, 18446744073709551615], got '" + oneLine(v) + "'";
        if (v.empty() || v.size() > 20 || v.find_first_not_of("0123456789") != std::string::npos) return why;
        if (v.size() == 20 && v > "18446744073709551615") return why;
        return "";
      },
      "SEED");
}

void addRunCommand(CLI::App& app, Action& action, const std::string& backend_help) {
  struct Options {
    RunOptions run;
    bool run_html = false;
  };
  auto o = std::make_shared<Options>();
  RunOptions& run = o->run;
  auto* c_run = app.add_subcommand("run", "Run one episode of a target file; writes DIR/trace.csv and DIR/summary.json");
  c_run->add_option("FILE", run.file, "Target file (YAML)")->required();
  c_run->add_option("--episode", run.episode, "Episode index (0-based)");
  c_run->add_option("--controller", run.controller, "Override the file's controller");
  c_run->add_option("--backend", run.backend, "Override the file's " + backend_help);
  c_run->add_option("--sim", run.sim, "kinematic (default: q += qdot dt) or mujoco (servos in a MuJoCo physics simulation)");
  c_run->add_option("--preset", run.preset, "Controller preset: paper (every addition beyond the paper off) or full (the defaults)");
  c_run->add_option("--param", run.params, "Set a controller parameter NAME=VALUE (repeatable; names as in params:)")
      ->allow_extra_args(false);
  c_run->add_option("--obstacles", run.obstacles, "An obstacle file (obstacles: [...]) added to every episode");
  c_run->add_option("--out", run.out, "Output folder")->required();
  c_run->add_flag("--html", o->run_html, "Also write DIR/run.html (the `sca view` replay)");
  c_run->callback([o, &action] {
    action = [o] {
      if (o->run_html) readThreeJs("");  // a missing three.js fails before the run
      const int code = runCommand(o->run, std::cout);
      if (o->run_html) {
        ViewOptions v;
        v.dirs = {o->run.out};
        v.out = o->run.out + "/run.html";
        viewCommand(v, std::cout);
      }
      return code;
    };
  });
}

void addViewCommand(CLI::App& app, Action& action) {
  auto view = std::make_shared<ViewOptions>();
  auto* c_view = app.add_subcommand("view", "A self-contained HTML page replaying one or two `sca run` folders in 3-D");
  c_view->add_option("DIR", view->dirs, "Output folder(s) of `sca run` (two: side by side)")->required()->expected(1, 2);
  c_view->add_option("-o,--out", view->out, "HTML file to write")->required();
  c_view->add_option("--compare", view->compare, "Also rerun the episode with this controller (e.g. none)");
  c_view->add_option("--three", view->three_js, std::string("three.js to inline (default: $SCA_THREE_JS, else ") +
                                                    kDefaultThreeJs + ")");
  c_view->add_option("--max-frames", view->max_frames, "Playback frames per run (the trace is strided to fit)");
  c_view->callback([view, &action] { action = [view] { return viewCommand(*view, std::cout); }; });
}

void addBatchCommand(CLI::App& app, Action& action, const std::string& backend_help) {
  auto o = std::make_shared<BatchOptions>();
  BatchOptions& batch = *o;
  auto* c_batch = app.add_subcommand(
      "batch", "Run many episodes on all cores; writes DIR/episodes.csv and DIR/summary.json");
  c_batch->add_option("FILE", batch.file, "Target file (YAML); or use --robot with --random");
  c_batch->add_option("--robot", batch.robot, "Robot model (folder or robot.yaml) for a random set");
  c_batch->add_option("--random", batch.random, "Number of random episodes (with --robot)");
  c_batch->add_option("--seed", batch.seed, "Seed of the random set (with --robot)")
      ->check(seedValidator());
  c_batch->add_option("--clearance", batch.clearance, "Minimum distance of random target postures [m] (default: yellow zone)");
  c_batch->add_option("--duration", batch.duration, "Episode duration [s] (with --robot)");
  c_batch->add_option("--retarget-every", batch.retarget_every,
                      "MIN,MAX: a new random target for every effector every MIN..MAX s while moving (with --robot)");
  c_batch->add_option("--controller", batch.controller, "Override the controller");
  c_batch->add_option("--backend", batch.backend, "Override the " + backend_help);
  c_batch->add_option("--sim", batch.sim, "kinematic (default: q += qdot dt) or mujoco (servos in a MuJoCo physics simulation)");
  c_batch->add_option("--effectors", batch.effectors, "Effector links A,B (with --robot; default: the manifest's)");
  c_batch->add_option("--chains", batch.chains, "Chains of the manifest the controller may move, e.g. torso,left_arm (with --robot; default: all)");
  c_batch->add_option("--shard", batch.shard, "Run every N-th episode from K (K/N)");
  c_batch->add_option("--threads", batch.threads, "Worker threads (default: all cores)");
  c_batch->add_flag("--quiet,-q", batch.quiet, "No progress bar, no table");
  c_batch->add_option("--preset", batch.preset, "Controller preset: paper (every addition beyond the paper off) or full (the defaults)");
  c_batch->add_option("--param", batch.params, "Set a controller parameter NAME=VALUE (repeatable; names as in params:)")
      ->allow_extra_args(false);
  c_batch->add_option("--obstacles", batch.obstacles, "An obstacle file (obstacles: [...]) added to every episode");
  c_batch->add_option("--out", batch.out, "Output folder")->required();
  c_batch->callback([o, c_batch, &action] {
    o->seed_given = c_batch->count("--seed") > 0;
    o->clearance_given = c_batch->count("--clearance") > 0;
    o->duration_given = c_batch->count("--duration") > 0;
    action = [o] { return batchCommand(*o, std::cout); };
  });
}

void addMergeCommand(CLI::App& app, Action& action) {
  auto merge = std::make_shared<MergeOptions>();
  auto* c_merge = app.add_subcommand("merge", "Combine the output folders of `batch --shard` into one");
  c_merge->add_option("DIR", merge->dirs, "Shard output folders")->required();
  c_merge->add_option("--out", merge->out, "Output folder")->required();
  c_merge->callback([merge, &action] { action = [merge] { return mergeCommand(*merge, std::cout); }; });
}

void addSweepCommand(CLI::App& app, Action& action) {
  auto sweep = std::make_shared<SweepOptions>();
  auto* c = app.add_subcommand("sweep", "A parameter study: many batches from a study file, locally or on Slurm; "
                                        "writes DIR/study.csv and DIR/plots/");
  c->add_option("SPEC", sweep->spec, "Study file (YAML)")->required();
  c->add_option("--out", sweep->out, "Output folder")->required();
  c->add_option("--threads", sweep->threads, "Cores to use (default: all); with --slurm: CPUs per array task (default 1)");
  c->add_flag("--quiet,-q", sweep->quiet, "No progress lines");
  c->add_flag("--collect", sweep->collect, "Only merge finished shards and write the study table and plots");
  c->add_flag("--slurm", sweep->slurm, "Submit the runs as a Slurm job array and a dependent collect job (sbatch)");
  c->add_option("--partition", sweep->partition, "Slurm partition (with --slurm)");
  c->add_option("--time", sweep->time, "Slurm time limit per task, e.g. 00:30:00 (with --slurm)");
  c->add_option("--shards-per-run", sweep->shards_per_run, "Array tasks per run, merged by the collect job (with --slurm)");
  c->add_flag("--dry-run", sweep->dry_run, "Print the job scripts and the sbatch commands; submit and write nothing (with --slurm)");
  c->callback([sweep, &action] { action = [sweep] { return sweepCommand(*sweep, std::cout); }; });
}

void addCompareCommand(CLI::App& app, Action& action) {
  auto cmp = std::make_shared<CompareOptions>();
  auto* c_cmp = app.add_subcommand("compare-distance", "The same postures through the ssl and fcl backends");
  c_cmp->add_option("--robot", cmp->robot, "Robot model (folder or robot.yaml)")->required();
  c_cmp->add_option("--samples", cmp->samples, "Random configurations within the joint limits");
  c_cmp->add_option("--seed", cmp->seed, "Seed of the random configurations")
      ->check(seedValidator());
  c_cmp->add_option("--trace", cmp->trace, "Also compare the postures of a run's trace.csv");
  c_cmp->add_option("--json", cmp->json, "Write the results as JSON");
  c_cmp->add_option("--radius", cmp->query_radius, "Query radius [m]");
  c_cmp->add_option("--warning-zone", cmp->warning_zone, "Coarse-to-fine threshold [m]");
  c_cmp->callback([cmp, &action] { action = [cmp] { return compareDistanceCommand(*cmp, std::cout); }; });
}

void addPlotCommand(CLI::App& app, Action& action) {
  auto plot = std::make_shared<PlotOptions>();
  auto* c_plot = app.add_subcommand("plot", "SVG figures like the paper's Fig. 6 from a `sca run` folder");
  c_plot->add_option("DIR", plot->dir, "Output folder of `sca run`")->required();
  c_plot->add_option("-o,--out", plot->out_dir, "Folder for the SVGs (default: DIR)");
  c_plot->add_option("--effector", plot->effector, "Effector to plot (default: the first with a target)");
  c_plot->callback([plot, &action] { action = [plot] { return plotCommand(*plot, std::cout); }; });
}

void addModelCommand(CLI::App& app, Action& action) {
  auto model = std::make_shared<ModelOptions>();
  auto* c_model = app.add_subcommand("model", "DOF, links, primitives per layer and allowed pairs of a robot model");
  c_model->add_option("MODEL", model->model, "Model folder or robot.yaml")->required();
  c_model->add_option("--svg", model->svg, "Draw the rest posture (front and side views)");
  c_model->callback([model, &action] { action = [model] { return modelCommand(*model, std::cout); }; });
}

void addBenchCommand(CLI::App& app, Action& action) {
  auto bench = std::make_shared<BenchOptions>();
  auto* c_bench = app.add_subcommand("bench", "Time the distance query and the control step on a robot (median, p99, p99.9)");
  c_bench->add_option("--robot", bench->robot, "Robot model (folder or robot.yaml)")->required();
  c_bench->add_option("--json", bench->json, "Write the results as JSON");
  c_bench->add_option("--samples", bench->samples, "Timed calls per row (default 20000)");
  c_bench->add_option("--seed", bench->seed, "Seed of the postures and targets")
      ->check(seedValidator());
  c_bench->add_option("--param", bench->params,
                      "Set a controller parameter NAME=VALUE for the control steps (repeatable; names as in params:)");
  c_bench->add_option("--obstacles", bench->obstacles,
                      "Time the robot against a table top of N spheres instead (ssl, fcl, brute; default samples 2000)");
  c_bench->add_option("--obstacle-radius", bench->obstacle_radius, "Radius of those spheres [m] (default 0.015)");
  c_bench->add_option("--moving", bench->moving, "Moving spheres and capsules beside the table (default 100, 0: none)");
  c_bench->add_flag("--no-scaling", bench->no_scaling, "Skip the rows for 100 .. 100,000 spheres and the exponent");
  c_bench->callback([bench, c_bench, &action] {
    bench->samples_given = c_bench->count("--samples") > 0;
    action = [bench] { return benchCommand(*bench, std::cout); };
  });
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sca: self-collision avoidance for humanoids (Sugiura et al. 2007)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("sca ") + SCA_VERSION, "Print the version and exit");
  const std::string backend_help = backendHelp();
  std::function<int()> action;

  addRunCommand(app, action, backend_help);
  addViewCommand(app, action);
  addBatchCommand(app, action, backend_help);
  addMergeCommand(app, action);
  addSweepCommand(app, action);
  addCompareCommand(app, action);
  addPlotCommand(app, action);
  addModelCommand(app, action);
  addFitCommand(app, action);
  addPairsCommand(app, action);
  addBenchCommand(app, action);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::cerr << "sca: " << oneLine(e.what()) << " (see --help)\n";
    return 2;
  }
  // A file-size limit (ulimit -f) makes write() fail with EFBIG, reported as a
  // failed write, instead of killing the process mid-file.
  std::signal(SIGXFSZ, SIG_IGN);
  try {
    return action ? action() : 2;
  } catch (const WriteError& e) {
    std::cerr << oneLine(e.what()) << "\n";
    return 3;
  } catch (const InputError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "sca: " << errorText(e) << "\n";
    return 2;
  } catch (...) {
    std::cerr << "sca: internal error (an unknown exception)\n";
    return 2;
  }
}
