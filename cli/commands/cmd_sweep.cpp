// sca sweep: a parameter study as many batches, on this machine
// (cli/runner/sweep_runs.cpp) or as Slurm job arrays (cli/runner/sweep_slurm.cpp).
#include <sca/runner/batch_plan.hpp>
#include <sca/runner/input_error.hpp>
#include <sca/runner/output_folder.hpp>
#include <sca/runner/sweep.hpp>
#include <sca/runner/text_io.hpp>

#include <cctype>
#include <cstdio>
#include <sstream>

namespace sca::runner {

int sweepCommand(const SweepOptions& o, std::ostream& out) {
  if (o.spec.empty()) throw InputError("sweep: give the study file");
  if (o.out.empty()) throw InputError("--out: required");
  if (o.threads < 0 || o.threads > kMaxThreads)
    throw InputError("--threads: must be in [0, " + std::to_string(kMaxThreads) + "] (0: all cores)");
  if (o.shards_per_run < 1 || o.shards_per_run > 100000) throw InputError("--shards-per-run: must be in [1, 100000]");
  if (!o.slurm && (o.dry_run || !o.partition.empty() || !o.time.empty() || o.shards_per_run != 1))
    throw InputError("--dry-run/--partition/--time/--shards-per-run: only with --slurm");
  if (o.slurm && o.collect) throw InputError("--collect: not with --slurm (the collect job runs it)");
  for (const std::string* s : {&o.partition, &o.time})
    for (char c : *s)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == ':' || c == ',' || c == '.'))
        throw InputError(oneLine("--partition/--time: unexpected character in '" + *s + "'"));
  const SweepStudy st = planSweep(o);
  checkOutputDir(o.out);
  {
    std::vector<std::string> inputs{st.spec.path};
    for (const BatchPlan& p : st.plans) {
      inputs.insert(inputs.end(), p.robot->files.begin(), p.robot->files.end());
      inputs.push_back(p.info.target_file);
      inputs.push_back(p.info.robot);
    }
    refuseInputAsOutputDir("--out", o.out,
                           {"study.csv", "timings.csv", "plots", "runs", "shards", "slurm", kLockFile, kIncompleteMarker},
                           inputs);
  }
  if (o.slurm && o.dry_run) return runSweepSlurm(st, o, out);  // writes nothing
  OutputFolder folder(o.out, {});  // the lock: one sweep (or collect) into a folder at a time
  int code = 0;
  if (o.collect) {
    std::ostringstream err;
    code = writeStudy(st, o, out, err, true, 0.0, -1);
    std::fputs(err.str().c_str(), stderr);
  } else if (o.slurm) {
    code = runSweepSlurm(st, o, out);
  } else {
    code = runSweepLocal(st, o, out);
  }
  folder.finish();
  return code;
}

}  // namespace sca::runner
