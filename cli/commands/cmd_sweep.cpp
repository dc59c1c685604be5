// sca sweep: a parameter study as many batches, on this machine
// (cli/runner/sweep_runs.cpp) or as Slurm job arrays (cli/runner/sweep_slurm.cpp).
#include <sca/runner/batch_plan.hpp>
#include <sca/runner/input_error.hpp>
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
  if (o.collect) {
    std::ostringstream err;
    const int code = writeStudy(st, o, out, err, true, 0.0, -1);
    std::fputs(err.str().c_str(), stderr);
    return code;
  }
  if (o.slurm) return runSweepSlurm(st, o, out);
  return runSweepLocal(st, o, out);
}

}  // namespace sca::runner
