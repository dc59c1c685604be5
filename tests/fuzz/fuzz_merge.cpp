// libFuzzer harness: the reader of `sca merge` (cli/formats/summary.cpp):
// a shard's summary.json (readSummaryHeader, checkShardSummary) and its
// episodes.csv (checkShardEpisodes: parseEpisodeRow and checkEpisodeRow on
// every row). The input is the summary, then a line "--- episodes.csv ---",
// then the CSV (no such line: the CSV is empty). Contract: an InputError with
// a one-line message, or a shard whose header compares equal to itself.
#include "fuzz_util.hpp"

#include <sca/runner/batch_plan.hpp>
#include <sca/runner/input_error.hpp>
#include <sca/runner/summary.hpp>

#include <sstream>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string separator = "\n--- episodes.csv ---\n";
  const auto cut = text.find(separator);
  const std::string summary = text.substr(0, cut);
  const std::string csv = cut == std::string::npos ? "" : text.substr(cut + separator.size());
  const std::string path = sca::fuzz::writeScratch(
      "summary.json", reinterpret_cast<const std::uint8_t*>(summary.data()), summary.size());
  sca::runner::SummaryHeader h;
  try {
    h = sca::runner::readSummaryHeader(path);
  } catch (const sca::runner::InputError& e) {
    sca::fuzz::checkMessage(e.what());
    return 0;
  }
  // A shard always belongs with itself (no NaN or unread field in the comparison).
  if (!sca::runner::batchInputDifference(h, h).empty()) __builtin_trap();
  try {
    sca::runner::checkShardSummary(h, path);
  } catch (const sca::runner::InputError& e) {
    sca::fuzz::checkMessage(e.what());
  }
  try {
    std::istringstream in(csv);
    const long rows = sca::runner::checkShardEpisodes(in, "episodes.csv", h.info.shard_k, h.info.shard_n,
                                                      h.info.sweep_episodes);
    // Accepted: exactly the shard's episodes.
    if (rows != (h.info.sweep_episodes - h.info.shard_k + h.info.shard_n - 1) / h.info.shard_n) __builtin_trap();
  } catch (const sca::runner::InputError& e) {
    sca::fuzz::checkMessage(e.what());
  }
  return 0;
}
