// The merge and count catalogue: shards that must not merge, episode rows no
// run writes, and counts that would allocate without bound, through the real
// binary (SCA_BINARY). Each row gives exit code 2, exactly one line on stderr
// with the expected problem (naming the file and line when a file is at
// fault), nothing on stdout, no output folder, and leaves every input as it was.
//
// One shard set (a 4-episode target file on a copy of models/asimo, run as
// shards 0/2 and 1/2) is built once per test binary; each row copies it and
// breaks one thing. The field rows change one input of shard 1's summary.json
// each, so removing any comparison of `sca merge` turns its row red; every
// controller parameter is changed in turn the same way, and each model file
// and the target file in turn for the content hash.
// Rows: merge integrity (kFields, kBadShards), counts that allocate (kBadCounts).
#include "../cli/cli_test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using sca::testing::lines;
using sca::testing::readText;
using sca::testing::Result;
using sca::testing::writeText;

const char* kTarget =
    "robot: model\nduration: 0.1\nepisodes:\n"
    "  - name: a\n    targets:\n      - {t: 0.0, effector: l_hand, position: [0.3, 0.2, 0.9]}\n"
    "  - name: b\n    targets:\n      - {t: 0.0, effector: r_hand, position: [0.3, -0.2, 0.9]}\n"
    "  - name: c\n    targets:\n      - {t: 0.0, effector: l_hand, position: [0.25, 0.2, 0.95]}\n"
    "  - name: d\n    targets:\n      - {t: 0.0, effector: r_hand, position: [0.25, -0.2, 0.95]}\n";

const char* kSrdf =
    "<?xml version=\"1.0\"?>\n<robot name=\"asimo\">\n"
    "  <disable_collisions link1=\"l_hand\" link2=\"r_hand\" reason=\"Never\"/>\n</robot>\n";

/// The shard set, built on first use and removed at exit: model/,
/// target.yaml, s0 and s1 (shards 0/2 and 1/2 of the target file).
struct ShardSet {
  fs::path base;
  ShardSet() {
    base = fs::temp_directory_path() / ("sca-catalogue-merge-" + std::to_string(std::random_device{}()));
    fs::create_directories(base / "model");
    const fs::path asimo = fs::path(SCA_SOURCE_DIR) / "models" / "asimo";
    for (const char* f : {"robot.yaml", "asimo.urdf", "asimo.collision.yaml"}) fs::copy_file(asimo / f, base / "model" / f);
    writeText(base / "model" / "robot.yaml", readText(base / "model" / "robot.yaml") + "srdf: asimo.srdf\n");
    writeText(base / "model" / "asimo.srdf", kSrdf);
    writeText(base / "target.yaml", kTarget);
    for (int k = 0; k < 2; ++k) {
      const std::string cmd = sca::testing::shellQuote(SCA_BINARY) + " batch " +
                              sca::testing::shellQuote((base / "target.yaml").string()) + " --shard " +
                              std::to_string(k) + "/2 --threads 1 --quiet --out " +
                              sca::testing::shellQuote((base / ("s" + std::to_string(k))).string()) + " > /dev/null 2>&1";
      const int status = std::system(cmd.c_str());
      if (!WIFEXITED(status) || (WEXITSTATUS(status) != 0 && WEXITSTATUS(status) != 1)) ADD_FAILURE() << cmd;
    }
  }
  ~ShardSet() {
    std::error_code ec;
    fs::remove_all(base, ec);
  }
};

const fs::path& shardSet() {
  static const ShardSet set;
  return set.base;
}

/// A copy of the shard set in a fresh scratch folder.
class Scratch : public sca::testing::Scratch {
 public:
  Scratch() {
    fs::copy(shardSet(), dir(), fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  }
  std::string subst(const std::string& a) const {
    if (a == "OUT") return (dir() / "out").string();
    if (a == "MODEL") return (dir() / "model").string();
    if (a == "TARGET") return (dir() / "target.yaml").string();
    if (a.rfind("DIR/", 0) == 0) return (dir() / a.substr(4)).string();
    return a;
  }
  /// Every file under the folder with its bytes (to check that nothing changed).
  std::map<std::string, std::string> snapshot() const {
    std::map<std::string, std::string> m;
    for (const auto& e : fs::recursive_directory_iterator(dir()))
      if (e.is_regular_file() && e.path().filename().string()[0] != '.') m[e.path().string()] = readText(e.path());
    return m;
  }
};

int lineOf(const std::string& text, const std::string& needle) {
  const auto at = text.find(needle);
  if (at == std::string::npos) return -1;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

/// Replaces the value of `"key": value` (one key per line, as sca writes JSON).
std::string setJsonValue(std::string text, const std::string& key, const std::string& value) {
  const std::string k = "\"" + key + "\": ";
  const auto at = text.find(k);
  if (at == std::string::npos) return "";
  const auto from = at + k.size();
  auto to = text.find_first_of(",\n}", from);
  if (text[from] == '"') to = text.find('"', from + 1) + 1;
  return text.replace(from, to - from, value);
}

/// Replaces one field of data row `row` (1-based) of an episodes.csv.
std::string setCsvField(const std::string& text, int row, int column, const std::string& value) {
  std::vector<std::string> ls = lines(text);
  std::string& l = ls.at(static_cast<std::size_t>(row));
  std::vector<std::string> f;
  std::string cur;
  for (char c : l + ",") {
    if (c == ',') {
      f.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  f.at(static_cast<std::size_t>(column)) = value;
  l.clear();
  for (std::size_t i = 0; i < f.size(); ++i) l += (i ? "," : "") + f[i];
  std::string out;
  for (const auto& x : ls) out += x + "\n";
  return out;
}

int column(const std::string& header, const std::string& name) {
  int i = 0;
  std::string cur;
  for (char c : header + ",") {
    if (c == ',') {
      if (cur == name) return i;
      ++i;
      cur.clear();
    } else {
      cur += c;
    }
  }
  return -1;
}

void expectBadInput(const Result& r, const fs::path& out) {
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "not one line: " << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_FALSE(fs::exists(out)) << "output folder left behind";
}

TEST(MergeCatalogue, BaselineShardsMerge) {
  Scratch s;
  const Result r = s.sca({"merge", s.subst("DIR/s0"), s.subst("DIR/s1"), "--out", s.subst("OUT")});
  EXPECT_TRUE(r.code == 0 || r.code == 1) << r.err;
  EXPECT_EQ(lines(readText(s.dir() / "out" / "episodes.csv")).size(), 5u);  // header + 4 rows
}

// ---- every input that shapes the results: shard 1 differs in exactly one ----

struct FieldRow {
  const char* key;    ///< key in summary.json (one per line)
  const char* value;  ///< its new text
  const char* field;  ///< the field the message must name
};

const FieldRow kFields[] = {
    {"controller", "\"pseudo-inverse\"", "controller differs"},
    {"backend", "\"fcl\"", "backend differs"},
    {"sim", "\"mujoco\"", "sim differs"},
    {"dt_s", "0.004", "dt_s differs"},
    {"duration_s", "0.2", "duration_s differs"},
    {"reach_tolerance_m", "0.002", "reach_tolerance_m differs"},
    {"query_radius_m", "0.3", "query_radius_m differs"},
    {"target_file", "\"/elsewhere/target.yaml\"", "input.target_file differs"},
    {"robot", "\"/elsewhere/model\"", "input.robot differs"},
    {"srdf", "\"/elsewhere/asimo.srdf\"", "input.srdf differs"},
    {"random_n", "3", "input.random_n differs"},
    {"seed", "\"7\"", "input.seed differs"},
    {"clearance_m", "0.07", "input.clearance_m differs"},
    {"random_duration_s", "1.5", "input.random_duration_s differs"},
    {"effectors", "\"l_hand\"", "input.effectors differs"},
    {"chains", "\"left_arm\"", "input.chains differs"},
    {"content_hash", "\"0123456789abcdef\"", "input.content_hash differs"},
    {"sweep_episodes", "5", "sweep_episodes differs"},
};

class FieldCase : public ::testing::TestWithParam<FieldRow> {};

TEST_P(FieldCase, MergeRefusesNamingTheFieldAndItsLine) {
  const FieldRow& c = GetParam();
  Scratch s;
  const fs::path summary = s.dir() / "s1" / "summary.json";
  const std::string text = setJsonValue(readText(summary), c.key, c.value);
  ASSERT_FALSE(text.empty()) << "no key " << c.key;
  ASSERT_NE(text, readText(summary)) << "the row changes nothing";
  writeText(summary, text);
  const auto before = s.snapshot();
  const Result r = s.sca({"merge", s.subst("DIR/s0"), s.subst("DIR/s1"), "--out", s.subst("OUT")});
  expectBadInput(r, s.subst("OUT"));
  EXPECT_NE(r.err.find(c.field), std::string::npos) << "expected '" << c.field << "' in: " << r.err;
  const std::string where = summary.string() + ":" + std::to_string(lineOf(text, std::string("\"") + c.key + "\":")) + ":";
  EXPECT_NE(r.err.find(where), std::string::npos) << "expected " << where << " in: " << r.err;
  EXPECT_EQ(s.snapshot(), before) << "an input changed";
}

INSTANTIATE_TEST_SUITE_P(Catalogue, FieldCase, ::testing::ValuesIn(kFields),
                         [](const ::testing::TestParamInfo<FieldRow>& i) { return std::string(i.param.key); });

/// Every controller parameter in the summary: a shard that ran another value does not merge.
TEST(MergeCatalogue, EveryControllerParameterIsCompared) {
  Scratch s;
  const fs::path summary = s.dir() / "s1" / "summary.json";
  const std::string original = readText(summary);
  const auto from = original.find("\"params\": {");
  ASSERT_NE(from, std::string::npos);
  const auto to = original.find('}', from);
  std::vector<std::string> names;
  for (const std::string& l : lines(original.substr(from, to - from))) {
    const auto q = l.find('"');
    if (q == std::string::npos || l.find("\"params\"") != std::string::npos) continue;
    names.push_back(l.substr(q + 1, l.find('"', q + 1) - q - 1));
  }
  ASSERT_GE(names.size(), 10u);
  for (const std::string& name : names) {
    std::string text = original;
    const std::string k = "\"" + name + "\": ";
    const auto at = text.find(k, from);
    const auto v = at + k.size();
    const auto end = text.find_first_of(",\n", v);
    const std::string value = text.substr(v, end - v) == "7.25" ? "8.25" : "7.25";
    text.replace(v, end - v, value);
    writeText(summary, text);
    const Result r = s.sca({"merge", s.subst("DIR/s0"), s.subst("DIR/s1"), "--out", s.subst("OUT")});
    expectBadInput(r, s.subst("OUT"));
    const std::string field = "params." + name + " differs";
    EXPECT_NE(r.err.find(field), std::string::npos) << "expected '" << field << "' in: " << r.err;
    const std::string where = summary.string() + ":" + std::to_string(lineOf(text, k)) + ":";
    EXPECT_NE(r.err.find(where), std::string::npos) << "expected " << where << " in: " << r.err;
  }
}

/// The content hash covers every file that shapes the run: shard 1 rerun after
/// a change that alters no other recorded input (a comment) does not merge.
TEST(MergeCatalogue, ShardOfChangedModelOrTargetFileIsRefused) {
  for (const char* file : {"model/robot.yaml", "model/asimo.urdf", "model/asimo.collision.yaml", "model/asimo.srdf",
                           "target.yaml"}) {
    Scratch s;
    const std::string f = file;
    const bool xml = f.find(".urdf") != std::string::npos || f.find(".srdf") != std::string::npos;
    writeText(s.dir() / f, readText(s.dir() / f) + (xml ? "<!-- changed -->\n" : "# changed\n"));
    // Shard 1 again, from the changed files, under the paths the summaries name.
    const fs::path target = shardSet() / "target.yaml";
    const fs::path model = shardSet() / "model";
    fs::rename(model, s.dir() / "model.orig");
    fs::rename(target, s.dir() / "target.orig");
    fs::copy(s.dir() / "model", model, fs::copy_options::recursive);
    fs::copy_file(s.dir() / "target.yaml", target);
    fs::remove_all(s.dir() / "s1");
    const Result b = s.sca({"batch", target.string(), "--shard", "1/2", "--threads", "1", "--quiet", "--out",
                            s.subst("DIR/s1")});
    fs::remove_all(model);
    fs::remove(target);
    fs::rename(s.dir() / "model.orig", model);
    fs::rename(s.dir() / "target.orig", target);
    ASSERT_LE(b.code, 1) << b.err;
    const Result r = s.sca({"merge", s.subst("DIR/s0"), s.subst("DIR/s1"), "--out", s.subst("OUT")});
    expectBadInput(r, s.subst("OUT"));
    EXPECT_NE(r.err.find("input.content_hash differs"), std::string::npos) << file << ": " << r.err;
  }
}

// ---- shard folders and summaries that are not a complete shard set ----

enum class Op { Json, Replace, Whole, Remove, CsvField, DupRow, DropRow, SwapRows };

struct BadShard {
  const char* name;
  const char* file;     ///< relative to the scratch folder
  Op op;
  const char* a;        ///< Json: key; Replace: text; CsvField: column name
  const char* b;        ///< the new text
  int row;              ///< CsvField: data row (1-based)
  const char* at;       ///< text of the broken file whose line the message gives (CsvField: the row's line);
                        ///< "": the file only (CsvField: its line); "-": no file
  const char* problem;
  std::vector<std::string> args;  ///< empty: merge DIR/s0 DIR/s1 --out OUT
};

const BadShard kBadShards[] = {
    // summary.json
    {"command_run", "s1/summary.json", Op::Json, "command", "\"run\"", 0, "\"command\":", "not a batch summary", {}},
    {"wall_negative", "s1/summary.json", Op::Json, "wall_s", "-1", 0, "\"wall_s\":", "wall_s cannot be negative", {}},
    {"interrupted", "s1/summary.json", Op::Json, "interrupted", "true", 0, "\"interrupted\":", "the shard was interrupted", {}},
    {"no_content_hash", "s1/summary.json", Op::Replace, "\"content_hash\"", "\"content_hush\"", 0, "", "no input.content_hash", {}},
    {"episodes_count_wrong", "s1/summary.json", Op::Json, "episodes", "3", 0, "\"episodes\":", "summary: 3 episodes, shard 1/2 of 4 has 2", {}},
    {"sweep_negative", "s1/summary.json", Op::Json, "sweep_episodes", "-4", 0, "\"sweep_episodes\":", "sweep_episodes must be in [0, 10000000]", {}},
    {"sweep_huge", "s1/summary.json", Op::Json, "sweep_episodes", "100000000000", 0, "\"sweep_episodes\":", "sweep_episodes must be in", {}},
    {"shard_count_huge", "s1/summary.json", Op::Json, "shard", "\"1/1000000000000\"", 0, "\"shard\":", "at most 100000 shards", {}},
    {"shard_reversed", "s1/summary.json", Op::Json, "shard", "\"2/1\"", 0, "", "bad shard '2/1'", {}},
    {"seed_text", "s1/summary.json", Op::Json, "seed", "\"seven\"", 0, "", "bad seed", {}},
    {"dt_nan", "s1/summary.json", Op::Json, "dt_s", "nan", 0, "\"dt_s\":", "'dt_s' is not a finite number", {}},
    {"wall_inf", "s1/summary.json", Op::Json, "wall_s", "inf", 0, "\"wall_s\":", "'wall_s' is not a finite number", {}},
    {"param_missing_key", "s1/summary.json", Op::Replace, "\"input\": {", "\"inputs\": {", 0, "", "missing key 'input'", {}},
    {"summary_truncated", "s1/summary.json", Op::Whole, "", "{\"controller\": \"x\",\n", 0, "", "not a summary", {}},
    {"summary_not_object", "s1/summary.json", Op::Whole, "", "[1, 2]\n", 0, "", "expected a JSON object", {}},
    {"summary_missing", "s1/summary.json", Op::Remove, "", "", 0, "-", "not a batch output folder", {}},
    {"csv_missing", "s1/episodes.csv", Op::Remove, "", "", 0, "-", "not a batch output folder", {}},
    // the shard set
    {"shard_missing", "", Op::Whole, "", "", 0, "-", "shard 1/2 is missing", {"merge", "DIR/s0", "--out", "OUT"}},
    {"shard_twice", "", Op::Whole, "", "", 0, "-", "given twice", {"merge", "DIR/s0", "DIR/s0", "DIR/s1", "--out", "OUT"}},
    {"out_is_a_shard", "", Op::Whole, "", "", 0, "-", "--out: must differ from the shard folders", {"merge", "DIR/s0", "DIR/s1", "--out", "DIR/s1"}},
    {"not_a_folder", "", Op::Whole, "", "", 0, "-", "not a batch output folder", {"merge", "DIR/s0", "DIR/nowhere", "--out", "OUT"}},
    // episodes.csv: impossible rows
    {"row_distance_nan", "s1/episodes.csv", Op::CsvField, "min_distance_m", "nan", 1, "", "min_distance_m: not a finite number", {}},
    {"row_distance_inf", "s1/episodes.csv", Op::CsvField, "min_distance_m", "inf", 2, "", "min_distance_m: not a finite number", {}},
    {"row_error_negative", "s1/episodes.csv", Op::CsvField, "final_error_m", "-0.5", 1, "", "final_error_m: cannot be negative", {}},
    {"row_peak_jerk_nan", "s1/episodes.csv", Op::CsvField, "peak_jerk", "nan", 1, "", "peak_jerk: not a finite number", {}},
    {"row_steps_negative", "s1/episodes.csv", Op::CsvField, "steps", "-20", 1, "", "steps: a count cannot be negative", {}},
    {"row_nan_count_negative", "s1/episodes.csv", Op::CsvField, "nan_count", "-1", 2, "", "nan_count: a count cannot be negative", {}},
    {"row_chatter_negative", "s1/episodes.csv", Op::CsvField, "chatter_steps", "-3", 1, "", "chatter_steps: a count cannot be negative", {}},
    {"row_status_unknown", "s1/episodes.csv", Op::CsvField, "status", "teleported", 1, "", "unknown status 'teleported'", {}},
    {"row_status_contradicts", "s1/episodes.csv", Op::CsvField, "emergency_stop", "1", 1, "", "contradicts the row's counts", {}},
    {"row_flag_two", "s1/episodes.csv", Op::CsvField, "red_zone_entered", "2", 2, "", "red_zone_entered: expected 0 or 1, got '2'", {}},
    {"row_reached_above_total", "s1/episodes.csv", Op::CsvField, "targets_reached", "5", 1, "", "targets_reached: 5 of 1 targets", {}},
    {"row_index_outside", "s1/episodes.csv", Op::CsvField, "index", "99", 2, "", "episode index 99 outside the sweep's 0..3", {}},
    {"row_index_negative", "s1/episodes.csv", Op::CsvField, "index", "-1", 1, "", "episode index -1 outside", {}},
    {"row_index_other_shard", "s1/episodes.csv", Op::CsvField, "index", "2", 2, "", "episode 2 is not of shard 1/2", {}},
    {"row_index_text", "s1/episodes.csv", Op::CsvField, "index", "one", 1, "", "index: not an integer", {}},
    {"row_duplicate", "s1/episodes.csv", Op::DupRow, "", "", 0, "", "episode 3 listed twice", {}},
    {"row_missing_last", "s1/episodes.csv", Op::DropRow, "", "", 0, "", "episode 3 of shard 1/2 missing", {}},
    {"rows_swapped", "s1/episodes.csv", Op::SwapRows, "", "", 0, "", "episode 1 missing (found 3)", {}},
    {"row_missing_first", "s1/episodes.csv", Op::CsvField, "index", "3", 1, "", "episode 1 missing (found 3)", {}},
    {"row_short", "s1/episodes.csv", Op::Replace, ",unreachable,", ",", 0, "", "fields, got", {}},
    {"csv_header_wrong", "s1/episodes.csv", Op::Replace, "index,", "idx,", 0, "idx,", "not an episodes.csv header", {}},
    {"csv_empty", "s1/episodes.csv", Op::Whole, "", "", 0, "", "not an episodes.csv header", {}},
};

class BadShardCase : public ::testing::TestWithParam<BadShard> {};

TEST_P(BadShardCase, MergeRefusesOneLineNothingWrittenInputsUnchanged) {
  const BadShard& c = GetParam();
  Scratch s;
  const fs::path path = s.dir() / c.file;
  std::string text = *c.file ? readText(path) : "";
  const std::string a = c.a, b = c.b;
  switch (c.op) {
    case Op::Json: text = setJsonValue(text, a, b); ASSERT_FALSE(text.empty()) << "no key " << a; break;
    case Op::Replace: {
      const auto at = text.find(a);
      ASSERT_NE(at, std::string::npos) << a;
      text.replace(at, a.size(), b);
      break;
    }
    case Op::Whole: text = b; break;
    case Op::Remove: break;
    case Op::CsvField: {
      const int col = column(lines(text)[0], a);
      ASSERT_GE(col, 0) << a;
      text = setCsvField(text, c.row, col, b);
      break;
    }
    case Op::DupRow: text += lines(text).back() + "\n"; break;
    case Op::DropRow: {
      auto ls = lines(text);
      ls.pop_back();
      text.clear();
      for (const auto& l : ls) text += l + "\n";
      break;
    }
    case Op::SwapRows: {
      auto ls = lines(text);
      std::swap(ls[1], ls[2]);
      text.clear();
      for (const auto& l : ls) text += l + "\n";
      break;
    }
  }
  if (*c.file) {
    if (c.op == Op::Remove)
      fs::remove(path);
    else
      writeText(path, text);
  }
  const auto before = s.snapshot();
  std::vector<std::string> args;
  for (const auto& x : c.args) args.push_back(s.subst(x));
  if (args.empty()) args = {"merge", s.subst("DIR/s0"), s.subst("DIR/s1"), "--out", s.subst("OUT")};
  const Result r = s.sca(args);
  const std::string out = args.back() == s.subst("DIR/s1") ? s.subst("OUT") : args.back();
  expectBadInput(r, out);
  EXPECT_NE(r.err.find(c.problem), std::string::npos) << "expected '" << c.problem << "' in: " << r.err;
  if (std::string(c.at) != "-") {
    std::string where = path.string() + ":";
    if (c.op == Op::CsvField) where += std::to_string(c.row + 1) + ":";  // the header is line 1
    else if (*c.at) where += std::to_string(lineOf(text, c.at)) + ":";
    EXPECT_NE(r.err.find(where), std::string::npos) << "expected " << where << " in: " << r.err;
  }
  EXPECT_EQ(s.snapshot(), before) << "an input changed";
}

INSTANTIATE_TEST_SUITE_P(Catalogue, BadShardCase, ::testing::ValuesIn(kBadShards),
                         [](const ::testing::TestParamInfo<BadShard>& i) { return std::string(i.param.name); });

// ---- counts that allocate: refused up front ----

struct BadCount {
  const char* name;
  std::vector<std::string> args;  ///< MODEL, TARGET, OUT, DIR/ replaced
  const char* file;               ///< written before the run (relative), "" none
  const char* text;               ///< its content
  const char* at;                 ///< text of that file whose line the message gives ("": none)
  const char* problem;
};

const BadCount kBadCounts[] = {
    {"random_above_memory", {"batch", "--robot", "MODEL", "--random", "9000000", "--out", "OUT"}, "", "", "", "need about"},
    {"random_above_limit", {"batch", "--robot", "MODEL", "--random", "10000001", "--out", "OUT"}, "", "", "", "--random: must be in [1, 10000000]"},
    {"shard_count_huge", {"batch", "TARGET", "--shard", "0/100001", "--out", "OUT"}, "", "", "", "--shard: at most 100000 shards"},
    {"shard_count_overflow", {"batch", "TARGET", "--shard", "0/99999999999999999999", "--out", "OUT"}, "", "", "", "--shard: expected K/N"},
    {"threads_above_limit", {"batch", "TARGET", "--threads", "257", "--out", "OUT"}, "", "", "", "--threads: must be in [0, 256]"},
    {"sweep_threads_above_limit", {"sweep", "DIR/study.yaml", "--threads", "100000", "--out", "OUT"}, "study.yaml",
     "robots: [model]\nsets:\n  - {random: 2}\n", "", "--threads: must be in [0, 256]"},
    {"compare_samples_above_limit", {"compare-distance", "--robot", "MODEL", "--samples", "10000001"}, "", "", "", "--samples: must be in [0, 1e7]"},
    {"compare_samples_above_memory", {"compare-distance", "--robot", "MODEL", "--samples", "9000000"}, "", "", "", "postures of asimo need about"},
    {"bench_samples_above_limit", {"bench", "--robot", "MODEL", "--samples", "100000000"}, "", "", "", "--samples: must be in [1, 1e7]"},
    {"target_random_above_memory", {"batch", "DIR/big.yaml", "--out", "OUT"}, "big.yaml",
     "robot: model\nrandom: {n: 9000000, seed: 1}\n", "random:", "need about"},
    {"target_random_above_limit", {"batch", "DIR/big.yaml", "--out", "OUT"}, "big.yaml",
     "robot: model\nrandom: {n: 10000001, seed: 1}\n", "10000001", "random.n: must be in [1, 10000000]"},
    {"sweep_runs_above_memory", {"sweep", "DIR/study.yaml", "--out", "OUT"}, "study.yaml",
     "robots: [model]\ngrid:\n  k: {from: 1, to: 1000, count: 1000}\n  yellow_zone: {from: 0.01, to: 0.09, count: 300}\nsets:\n  - {random: 2}\n", "", "300000 runs need about"},
    {"sweep_runs_above_limit", {"sweep", "DIR/study.yaml", "--out", "OUT"}, "study.yaml",
     "robots: [model]\ngrid:\n  k: {from: 1, to: 100000, count: 100000}\n  yellow_zone: [0.04, 0.05, 0.06, 0.07, 0.08, 0.09, 0.1, 0.11, 0.12, 0.13, 0.14]\nsets:\n  - {random: 2}\n", "", "runs (at most 1000000)"},
    {"sweep_plans_above_memory", {"sweep", "DIR/study.yaml", "--out", "OUT"}, "study.yaml",
     "robots: [model]\ngrid:\n  k: {from: 1, to: 700, count: 700}\nsets:\n  - {random: 200000}\n", "", "the plans of the study's 700 runs need about"},
    {"sweep_file_plans_above_memory", {"sweep", "DIR/study.yaml", "--out", "OUT"}, "study.yaml",
     "robots: [model]\ngrid:\n  k: {from: 1, to: 7000, count: 7000}\nsets:\n  - {file: set.yaml}\n", "k: {from",
     "the plans of the study's 7000 runs need about"},
    {"sweep_set_above_memory", {"sweep", "DIR/study.yaml", "--out", "OUT"}, "study.yaml",
     "robots: [model]\nsets:\n  - {random: 9000000}\n", "", "need about"},
};

class BadCountCase : public ::testing::TestWithParam<BadCount> {};

TEST_P(BadCountCase, RefusedUpFrontOneLineNoOutput) {
  const BadCount& c = GetParam();
  Scratch s;
  if (*c.file) writeText(s.dir() / c.file, c.text);
  writeText(s.dir() / "set.yaml", "robot: model\nrandom: {n: 20000, seed: 1}\n");  // a study's target-file set
  std::vector<std::string> args;
  for (const auto& a : c.args) args.push_back(s.subst(a));
  const auto before = s.snapshot();
  const Result r = s.sca(args);
  expectBadInput(r, s.subst("OUT"));
  EXPECT_NE(r.err.find(c.problem), std::string::npos) << "expected '" << c.problem << "' in: " << r.err;
  if (*c.at) {
    const std::string where = (s.dir() / c.file).string() + ":" + std::to_string(lineOf(c.text, c.at)) + ":";
    EXPECT_NE(r.err.find(where), std::string::npos) << "expected " << where << " in: " << r.err;
  }
  EXPECT_EQ(s.snapshot(), before) << "an input changed";
}

INSTANTIATE_TEST_SUITE_P(Catalogue, BadCountCase, ::testing::ValuesIn(kBadCounts),
                         [](const ::testing::TestParamInfo<BadCount>& i) { return std::string(i.param.name); });

TEST(MergeCatalogue, HasAtLeastFortyFiveRows) {
  const std::size_t n = sizeof(kFields) / sizeof(kFields[0]) + sizeof(kBadShards) / sizeof(kBadShards[0]) +
                        sizeof(kBadCounts) / sizeof(kBadCounts[0]);
  EXPECT_GE(n, 45u);
}

}  // namespace

