// sca sweep through the real binary: study files (bad ones: one line
// file:line:col, exit 2, nothing written), a local study and its table, plots
// and run folders (each the folder `sca batch` writes for the same options),
// resuming, the table of an incomplete study, and the Slurm scripts (dry run).
#include "cli_test_util.hpp"

#include <sca/runner/text_io.hpp>

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <regex>
#include <thread>

using sca::testing::readText;
using sca::testing::Scratch;
using sca::testing::writeText;
namespace fs = std::filesystem;

namespace {

const std::string kAsimo = std::string(SCA_SOURCE_DIR) + "/models/asimo";

/// 2 controllers x 2 values of k on ASIMO, 3 short random episodes: 4 runs.
std::string smallStudy() {
  return "description: a small study\n"
         "robots:\n"
         "  - {name: asimo, model: " + kAsimo + "}\n"
         "controllers: [nullspace-task-interval, none]\n"
         "grid:\n"
         "  k: [10, 20]\n"
         "sets:\n"
         "  - {random: 3, seeds: [5], duration: 3}\n";
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  std::string l;
  while (std::getline(in, l)) v.push_back(l);
  return v;
}

fs::file_time_type mtime(const fs::path& p) { return fs::last_write_time(p); }

}  // namespace

TEST(Sweep, BadStudyFilesAreOneLineErrorsWithPositionAndWriteNothing) {
  Scratch s;
  struct Case {
    std::string text, where, says;
  };
  const std::string robot = "robots: [" + kAsimo + "]\n";
  const std::vector<Case> cases = {
      {robot + "sets: [{random: 2}]\nbogus: 1\n", ":3:1:", "unknown key 'bogus'"},
      {robot + "grid:\n  kk: [1, 2]\nsets: [{random: 2}]\n", ":3:3:", "unknown parameter 'kk'"},
      {robot + "grid:\n  k: [1, 1]\nsets: [{random: 2}]\n", ":3:10:", "duplicate value 1"},
      {robot + "grid:\n  k: {from: 3, to: 1, step: 1}\nsets: [{random: 2}]\n", ":3:20:", "smaller than 'from'"},
      {robot + "grid:\n  yellow_zone: [0.04, 0.2]\nsets: [{random: 2}]\n", ":3:3:", "yellow_zone must not exceed warning_zone"},
      {robot + "controllers: [nullspace, none]\nsets: [{random: 2}]\n", ":2:15:", "unknown controller 'nullspace'"},
      {robot + "sets: [{random: 0}]\n", ":2:17:", "must be in [1, 10000000]"},
      {robot + "sets: [{random: 2, file: x.yaml}]\n", ":2:8:", "either 'random: N' or 'file: PATH'"},
      {"robots: [no/such/robot]\nsets: [{random: 2}]\n", ":1:10:", "does not exist"},
      {robot + "sets: [{random: 2, seeds: [1, 1]}]\n", ":2:31:", "duplicate seed 1"},
      {robot + "params: {k: -1}\nsets: [{random: 2}]\n", ":2:13:", "must be >= 0"},
      {robot + "sets: [{random: 2}\n", ":", "YAML syntax error"},
  };
  for (const Case& c : cases) {
    writeText(s / "study.yaml", c.text);
    const auto r = s.sca({"sweep", (s / "study.yaml").string(), "--out", (s / "out").string()});
    EXPECT_EQ(r.code, 2) << c.text << r.err;
    EXPECT_NE(r.err.find("study.yaml" + c.where), std::string::npos) << c.text << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.text << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(s / "out")) << c.text;
  }
  // Options that belong to --slurm.
  writeText(s / "study.yaml", smallStudy());
  const auto r = s.sca({"sweep", (s / "study.yaml").string(), "--out", (s / "out").string(), "--shards-per-run", "2"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("only with --slurm"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(s / "out"));
}

TEST(Sweep, LocalStudyWritesTheTableThePlotsAndTheBatchFolders) {
  Scratch s;
  writeText(s / "study.yaml", smallStudy());
  const fs::path out = s / "out";
  auto r = s.sca({"sweep", (s / "study.yaml").string(), "--out", out.string(), "--threads", "2"});
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("4 to run"), std::string::npos) << r.out;
  const std::string table = readText(out / "study.csv");
  const auto rows = lines(table);
  ASSERT_EQ(rows.size(), 5u) << table;
  EXPECT_EQ(rows[0].rfind("run,status,robot,controller,set,seed,k,reach_rate,episodes,", 0), 0u) << rows[0];
  EXPECT_EQ(rows[1].rfind("asimo-nullspace-task-interval-random3-s5-k=10,complete,asimo,nullspace-task-interval,random3,5,10,", 0), 0u)
      << rows[1];
  EXPECT_EQ(rows[4].rfind("asimo-none-random3-s5-k=20,complete,asimo,none,random3,5,20,", 0), 0u) << rows[4];
  EXPECT_EQ(table.find("wall"), std::string::npos) << "timings belong in timings.csv";
  EXPECT_EQ(table.find(s.dir().string()), std::string::npos) << "no paths in the table";
  EXPECT_EQ(lines(readText(out / "timings.csv")).size(), 5u);
  const std::string plot = readText(out / "plots" / "k.svg");
  EXPECT_NE(plot.find("<svg"), std::string::npos);
  for (const char* title : {"Reach rate", "Red-zone episodes", "Minimum distance", "Peak jerk"})
    EXPECT_NE(plot.find(title), std::string::npos) << title;

  // A run folder is what `sca batch` writes for the same options.
  r = s.sca({"batch", "--robot", kAsimo, "--random", "3", "--seed", "5", "--duration", "3", "--controller", "none",
             "--param", "k=20", "--quiet", "--out", (s / "direct").string()});
  ASSERT_LE(r.code, 1) << r.err;
  EXPECT_EQ(readText(out / "runs" / "asimo-none-random3-s5-k=20" / "episodes.csv"), readText(s / "direct" / "episodes.csv"));
  const std::string summary = readText(s / "direct" / "summary.json");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(summary, m, std::regex("\"targets_reached\": ([0-9]+)")));
  const auto f = sca::runner::splitCsvLine(rows[4]);
  EXPECT_EQ(f[11], m[1].str()) << rows[4];  // targets_reached
}

TEST(Sweep, RerunSkipsFinishedRunsAndRedoesOnlyTheBrokenOnes) {
  Scratch s;
  writeText(s / "study.yaml", smallStudy());
  const fs::path out = s / "out";
  ASSERT_EQ(s.sca({"sweep", (s / "study.yaml").string(), "--out", out.string(), "-q"}).code, 0);
  const std::string table = readText(out / "study.csv");
  const fs::path a = out / "runs" / "asimo-none-random3-s5-k=10" / "summary.json";
  const fs::path b = out / "runs" / "asimo-nullspace-task-interval-random3-s5-k=20" / "summary.json";
  const auto a_time = mtime(a);

  auto r = s.sca({"sweep", (s / "study.yaml").string(), "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("4 finished before, 0 to run"), std::string::npos) << r.out;
  EXPECT_EQ(mtime(a), a_time);

  // A summary of an interrupted batch, and one of other inputs: both redone, nothing else.
  std::string text = readText(b);
  text.replace(text.find("\"interrupted\": false"), 20, "\"interrupted\": true");
  writeText(b, text);
  const fs::path c = out / "runs" / "asimo-none-random3-s5-k=20" / "summary.json";
  text = readText(c);
  text.replace(text.find("\"k\": 20"), 7, "\"k\": 21");
  writeText(c, text);
  r = s.sca({"sweep", (s / "study.yaml").string(), "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("2 finished before, 2 to run"), std::string::npos) << r.out;
  EXPECT_EQ(mtime(a), a_time);
  EXPECT_EQ(readText(out / "study.csv"), table);

  // --collect over a study with a run gone: a `missing` row naming it, exit 1.
  fs::remove(a);
  r = s.sca({"sweep", (s / "study.yaml").string(), "--out", out.string(), "--collect"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("run asimo-none-random3-s5-k=10 missing"), std::string::npos) << r.err;
  const auto rows = lines(readText(out / "study.csv"));
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[3], "asimo-none-random3-s5-k=10,missing,asimo,none,random3,5,10,,,,,,,,,,,,,,,,,,");
  r = s.sca({"sweep", (s / "study.yaml").string(), "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("3 finished before, 1 to run"), std::string::npos) << r.out;
  EXPECT_EQ(readText(out / "study.csv"), table);
}

TEST(Sweep, TargetFileSetsAndRangesExpandAsWritten) {
  Scratch s;
  writeText(s / "study.yaml", "robots: [{name: asimo, model: " + kAsimo + "}]\n"
                              "grid:\n  yellow_zone: {from: 0.04, to: 0.06, count: 3}\n"
                              "sets:\n  - {file: " + kAsimo + "/fig6.yaml}\n");
  const auto r = s.sca({"sweep", (s / "study.yaml").string(), "--out", (s / "out").string(), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = lines(readText(s / "out" / "study.csv"));
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[1].rfind("asimo-nullspace-task-interval-fig6-yellow_zone=0.04,complete,asimo,nullspace-task-interval,fig6,,0.04,", 0), 0u) << rows[1];
  EXPECT_EQ(rows[2].rfind("asimo-nullspace-task-interval-fig6-yellow_zone=0.05,complete", 0), 0u) << rows[2];
  EXPECT_EQ(rows[3].rfind("asimo-nullspace-task-interval-fig6-yellow_zone=0.06,complete", 0), 0u) << rows[3];
  EXPECT_TRUE(fs::exists(s / "out" / "plots" / "yellow_zone.svg"));
}

TEST(Sweep, SlurmDryRunPrintsTheArrayAndTheDependentCollectJobAndWritesNothing) {
  Scratch s;
  writeText(s / "study.yaml", smallStudy());
  const auto r = s.sca({"sweep", (s / "study.yaml").string(), "--out", (s / "out").string(), "--slurm",
                        "--shards-per-run", "2", "--partition", "batch", "--time", "00:10:00", "--dry-run"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(s / "out"));
  EXPECT_NE(r.out.find("# 8 of 8 array tasks to run"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("#SBATCH --array=0-7\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("#SBATCH --partition=batch\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("#SBATCH --time=00:10:00\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  7) task=7  # asimo-none-random3-s5-k=20 shard 1/2\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("    set -- batch --robot '" + kAsimo + "' --random 3 --seed 5 --duration 3 --controller 'none' --param 'k=20' "
                       "--shard 1/2 --threads 1 --quiet --out '" + (s / "out").string() +
                       "/shards/asimo-none-random3-s5-k=20/1'"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("--dependency=afterok:JOBID --kill-on-invalid-dep=yes"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("exec >> \"$logs/task-$task.out\" 2>&1\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("sweep '" + (s / "study.yaml").string() + "' --out '" + (s / "out").string() + "' --collect"),
            std::string::npos)
      << r.out;
}

TEST(Sweep, CollectNamesTheTasksOfMissingRunsFromTheSlurmLogs) {
  Scratch s;
  writeText(s / "study.yaml", smallStudy());
  const fs::path out = s / "out";
  ASSERT_EQ(s.sca({"sweep", (s / "study.yaml").string(), "--out", out.string(), "-q"}).code, 0);
  // As `--slurm` leaves it (tasks.tsv, a start line per task start): task 1
  // started twice (requeued) and died, task 2 never started.
  fs::create_directories(out / "slurm" / "logs");
  writeText(out / "slurm" / "tasks.tsv",
            "0\tasimo-nullspace-task-interval-random3-s5-k=10\t0/1\n1\tasimo-nullspace-task-interval-random3-s5-k=20\t0/1\n"
            "2\tasimo-none-random3-s5-k=10\t0/1\n3\tasimo-none-random3-s5-k=20\t0/1\n");
  writeText(out / "slurm" / "logs" / "task-1.starts", "task 1: array task 7_1, restart 0, on n1\n"
                                                       "task 1: array task 7_1, restart 1, on n2\n");
  fs::remove(out / "runs" / "asimo-nullspace-task-interval-random3-s5-k=20" / "summary.json");
  fs::remove_all(out / "runs" / "asimo-none-random3-s5-k=10");
  const auto r = s.sca({"sweep", (s / "study.yaml").string(), "--out", out.string(), "--collect"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("run asimo-nullspace-task-interval-random3-s5-k=20 missing: started, no summary.json\n"
                       "  shard 0/1: array task 1 started 2 times (requeued), did not finish; log "),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("run asimo-none-random3-s5-k=10 missing: not started\n  shard 0/1: array task 2 never started\n"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("2 of 4 runs missing"), std::string::npos) << r.err;
  const auto rows = lines(readText(out / "study.csv"));
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[2].rfind("asimo-nullspace-task-interval-random3-s5-k=20,missing,", 0), 0u);
  EXPECT_EQ(rows[3].rfind("asimo-none-random3-s5-k=10,missing,", 0), 0u);
  EXPECT_EQ(rows[4].rfind("asimo-none-random3-s5-k=20,complete,", 0), 0u);
}

TEST(Sweep, SigintKeepsTheFinishedRunsAndTheRerunDoesTheRest) {
  Scratch s;
  std::string seeds;
  for (int i = 1; i <= 40; ++i) seeds += (i > 1 ? ", " : "") + std::to_string(i);
  writeText(s / "study.yaml", "robots: [" + kAsimo + "]\nsets:\n  - {random: 10, duration: 1, seeds: [" + seeds + "]}\n");
  const fs::path out = s / "out";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string log = (s / "stderr").string();
    if (!freopen(log.c_str(), "w", stderr) || !freopen("/dev/null", "w", stdout)) _exit(126);
    const std::string spec = (s / "study.yaml").string();
    execl(SCA_BINARY, SCA_BINARY, "sweep", spec.c_str(), "--out", out.c_str(), "--threads", "1",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // Interrupt once two runs have finished.
  auto finished = [&] {
    long n = 0;
    std::error_code ec;
    if (fs::is_directory(out / "runs", ec))
      for (const auto& e : fs::directory_iterator(out / "runs", ec)) n += fs::exists(e.path() / "summary.json") ? 1 : 0;
    return n;
  };
  const auto t0 = std::chrono::steady_clock::now();
  while (finished() < 2 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130) << readText(s / "stderr");
  EXPECT_NE(readText(s / "stderr").find("interrupted"), std::string::npos);
  const std::string table = readText(out / "study.csv");
  long done = 0, missing = 0;
  for (const std::string& row : lines(table)) {
    done += row.find(",complete,") != std::string::npos ? 1 : 0;
    missing += row.find(",missing,") != std::string::npos ? 1 : 0;
  }
  EXPECT_EQ(lines(table).size(), 41u);
  EXPECT_GE(done, 2);
  EXPECT_GE(missing, 1) << "the study finished before the interrupt";
  EXPECT_EQ(done + missing, 40);
  const auto r = s.sca({"sweep", (s / "study.yaml").string(), "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find(std::to_string(done) + " finished before, " + std::to_string(missing) + " to run"), std::string::npos)
      << r.out;
  const std::string after = readText(out / "study.csv");
  EXPECT_EQ(after.find(",missing,"), std::string::npos);
  EXPECT_EQ(lines(after).size(), 41u);
}

TEST(Sweep, TheReadmeStudyFileIsAValidStudy) {
  // The YAML block of the README's "Parameter studies" section, with its
  // relative paths made real: ../models/asimo, and g1 a robot folder.
  const std::string readme = readText(fs::path(SCA_SOURCE_DIR) / "README.md");
  const auto section = readme.find("## Parameter studies (`sca sweep`)");
  ASSERT_NE(section, std::string::npos);
  const auto begin = readme.find("```yaml\n", section);
  ASSERT_NE(begin, std::string::npos);
  const auto end = readme.find("```\n", begin + 8);
  const std::string spec = readme.substr(begin + 8, end - begin - 8);
  Scratch s;
  fs::create_directories(s / "models");
  fs::create_directories(s / "study");
  fs::create_directory_symlink(kAsimo, s / "models" / "asimo");
  fs::create_directory_symlink(kAsimo, s / "study" / "g1");
  writeText(s / "study" / "study.yaml", spec);
  const auto r = s.sca({"sweep", (s / "study" / "study.yaml").string(), "--out", (s / "out").string(), "--slurm", "--dry-run"});
  ASSERT_EQ(r.code, 0) << r.err << spec;
  // random set: 2 robots x 2 seeds x 2 controllers x 3 x 3 grid values; the file: 2 controllers x 9.
  EXPECT_NE(r.out.find("# 90 of 90 array tasks to run"), std::string::npos) << r.out.substr(0, 200);
  EXPECT_NE(r.out.find("# g1-gradient-nullspace-random100-s2-yellow_zone=0.06-k=30\n"), std::string::npos);
  EXPECT_NE(r.out.find("# asimo-nullspace-task-interval-fig6-yellow_zone=0.04-k=10\n"), std::string::npos);
  EXPECT_FALSE(fs::exists(s / "out"));
}

TEST(Sweep, FinishedShardsAreMergedNotRerun) {
  Scratch s;
  writeText(s / "study.yaml", smallStudy());
  const fs::path out = s / "out";
  const std::string id = "asimo-none-random3-s5-k=20";
  for (const char* shard : {"0/2", "1/2"}) {
    const auto r = s.sca({"batch", "--robot", kAsimo, "--random", "3", "--seed", "5", "--duration", "3", "--controller",
                          "none", "--param", "k=20", "--shard", shard, "--quiet", "--out",
                          (out / "shards" / id / std::string(1, shard[0])).string()});
    ASSERT_LE(r.code, 1) << r.err;
  }
  // The same batch unsharded, for comparison.
  ASSERT_LE(s.sca({"batch", "--robot", kAsimo, "--random", "3", "--seed", "5", "--duration", "3", "--controller", "none",
                   "--param", "k=20", "--quiet", "--out", (s / "whole").string()})
                .code,
            1);
  const auto r = s.sca({"sweep", (s / "study.yaml").string(), "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("1 finished before, 3 to run"), std::string::npos) << r.out;
  EXPECT_EQ(readText(out / "runs" / id / "episodes.csv"), readText(s / "whole" / "episodes.csv"));
  EXPECT_NE(readText(out / "study.csv").find(id + ",complete,"), std::string::npos);
}

// The sweep merges shards through the checks of `sca merge`: a shard with an
// impossible row or of other inputs leaves its run missing, nothing merged.
TEST(Sweep, ShardsThatMergeWouldRefuseAreNotMerged) {
  Scratch s;
  writeText(s / "study.yaml", smallStudy());
  const fs::path out = s / "out";
  const std::string id = "asimo-none-random3-s5-k=20";
  for (const char* shard : {"0/2", "1/2"}) {
    const auto r = s.sca({"batch", "--robot", kAsimo, "--random", "3", "--seed", "5", "--duration", "3", "--controller",
                          "none", "--param", "k=20", "--shard", shard, "--quiet", "--out",
                          (out / "shards" / id / std::string(1, shard[0])).string()});
    ASSERT_LE(r.code, 1) << r.err;
  }
  const fs::path summary = out / "shards" / id / "1" / "summary.json";
  const fs::path csv = out / "shards" / id / "1" / "episodes.csv";
  const std::string good_csv = readText(csv);
  auto collect = [&] { return s.sca({"sweep", (s / "study.yaml").string(), "--out", out.string(), "--collect"}); };
  auto replaced = [](std::string text, const std::string& a, const std::string& b) {
    const auto at = text.find(a);
    EXPECT_NE(at, std::string::npos) << a;
    return at == std::string::npos ? text : text.replace(at, a.size(), b);
  };
  const std::string claimed = readText(summary);
  {
    writeText(csv, replaced(good_csv, "\n1,", "\nx1,"));  // not a number in the index column
    collect();
    EXPECT_FALSE(fs::exists(out / "runs" / id / "summary.json"));
    const std::string header = good_csv.substr(0, good_csv.find('\n') + 1);
    std::string row = good_csv.substr(header.size());
    // min_distance_m (the 7th column) NaN
    std::size_t at = 0;
    for (int i = 0; i < 6; ++i) at = row.find(',', at) + 1;
    row.replace(at, row.find(',', at) - at, "nan");
    writeText(csv, header + row);
    collect();
    EXPECT_FALSE(fs::exists(out / "runs" / id / "summary.json")) << "merged a NaN distance";
  }
  writeText(csv, good_csv);
  writeText(summary, replaced(claimed, "\"content_hash\": \"", "\"content_hash\": \"0"));
  collect();
  EXPECT_FALSE(fs::exists(out / "runs" / id / "summary.json")) << "merged a shard of other model files";
  writeText(summary, replaced(claimed, "\"seed\": \"5\"", "\"seed\": \"6\""));
  collect();
  EXPECT_FALSE(fs::exists(out / "runs" / id / "summary.json")) << "merged a shard of another seed";
  // Restored, the shards merge (the checks above failed for the change alone).
  writeText(summary, claimed);
  const auto r = collect();
  EXPECT_TRUE(fs::exists(out / "runs" / id / "summary.json")) << r.err;
  EXPECT_NE(readText(out / "study.csv").find(id + ",complete,"), std::string::npos);
}
