#pragma once
// An output folder held by one sca command, and the refusal to write over an
// input. A command that writes a folder (run, batch, merge, sweep) creates it,
// takes an exclusive lock on DIR/.sca.lock (flock: a second command into the
// same folder is refused, and the lock goes with the process however it ends),
// removes the outputs a previous command left (the summary first) and writes
// DIR/.sca-incomplete, which it removes only after its last output is in place.
// A folder with that marker was left by a command that was killed, crashed or
// is still running: merge, view, plot and sweep refuse or redo it.
#include <string>
#include <vector>

namespace sca::runner {

constexpr const char* kLockFile = ".sca.lock";
constexpr const char* kIncompleteMarker = ".sca-incomplete";

class OutputFolder {
 public:
  /// Creates and locks `dir` (InputError when another command holds it),
  /// removes the files `stale` (names in `dir`), writes the marker.
  OutputFolder(const std::string& dir, const std::vector<std::string>& stale);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;
  /// Every output is in place: removes the marker.
  void finish();

 private:
  std::string dir_;
  int fd_ = -1;
};

/// True when `dir` holds the marker of a command that did not finish.
bool folderIncomplete(const std::string& dir);
/// Throws InputError "DIR: incomplete (...)" when folderIncomplete(dir).
void checkFolderComplete(const std::string& dir);

/// The same file: one inode (also through symlinks and hard links), or the
/// same path after resolving symlinks when either does not exist yet.
bool sameFile(const std::string& a, const std::string& b);
/// Refuses, before anything is written, an output that is one of `inputs`
/// (InputError "OPTION: 'OUT' is an input of this command (INPUT)").
void refuseInputAsOutput(const std::string& option, const std::string& output, const std::vector<std::string>& inputs);
/// The same for an output folder `dir`: the folder itself and each file
/// `names` the command writes or removes in it.
void refuseInputAsOutputDir(const std::string& option, const std::string& dir, const std::vector<std::string>& names,
                            const std::vector<std::string>& inputs);

}  // namespace sca::runner
