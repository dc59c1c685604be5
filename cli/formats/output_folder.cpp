#include <sca/collision/output_file.hpp>
#include <sca/collision/utf8.hpp>
#include <sca/runner/input_error.hpp>
#include <sca/runner/output_folder.hpp>
#include <sca/runner/text_io.hpp>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

namespace sca::runner {

namespace fs = std::filesystem;

OutputFolder::OutputFolder(const std::string& dir, const std::vector<std::string>& stale) : dir_(dir) {
  createOutputDir(dir);
  const std::string lock = (fs::path(dir) / kLockFile).string();
  // O_NOFOLLOW: a symlink planted as the lock file is not followed.
  fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd_ < 0) throw collision::WriteError(collision::printable(lock) + ": write failed: " + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int e = errno;
    ::close(fd_);
    fd_ = -1;
    if (e == EWOULDBLOCK)
      throw InputError(collision::printable(dir) + ": another sca command is writing into this folder (" + kLockFile +
                       " is locked)");
    throw collision::WriteError(collision::printable(lock) + ": write failed: " + std::strerror(e));
  }
  // The marker first, then the stale outputs go: a folder is never without
  // both its marker and a consistent set of outputs.
  collision::writeOutputFile((fs::path(dir) / kIncompleteMarker).string(),
                             "an sca command (pid " + std::to_string(::getpid()) + ") is writing this folder\n");
  for (const std::string& name : stale) {
    std::error_code ec;
    fs::remove(fs::path(dir) / name, ec);
  }
}

OutputFolder::~OutputFolder() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock; the marker stays unless finish() ran
}

void OutputFolder::finish() {
  const std::string marker = (fs::path(dir_) / kIncompleteMarker).string();
  if (::unlink(marker.c_str()) != 0 && errno != ENOENT)
    throw collision::WriteError(collision::printable(marker) + ": write failed: " + std::strerror(errno));
}

bool folderIncomplete(const std::string& dir) {
  struct stat st {};
  return ::lstat((fs::path(dir) / kIncompleteMarker).c_str(), &st) == 0;
}

void checkFolderComplete(const std::string& dir) {
  if (folderIncomplete(dir))
    throw InputError(collision::printable(dir) + ": incomplete (" + kIncompleteMarker +
                     ": the sca command writing it was killed, crashed or is still running)");
}

bool sameFile(const std::string& a, const std::string& b) {
  struct stat sa {}, sb {};
  if (::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0) return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
  std::error_code ea, eb;
  const fs::path ca = fs::weakly_canonical(fs::absolute(a), ea), cb = fs::weakly_canonical(fs::absolute(b), eb);
  return !ea && !eb && ca == cb;
}

void refuseInputAsOutput(const std::string& option, const std::string& output, const std::vector<std::string>& inputs) {
  if (output.empty()) return;
  for (const std::string& in : inputs)
    if (!in.empty() && sameFile(output, in))
      throw InputError(option + ": '" + collision::printable(output) + "' is an input of this command (" +
                       collision::printable(in) + "); refusing to overwrite it");
}

void refuseInputAsOutputDir(const std::string& option, const std::string& dir, const std::vector<std::string>& names,
                            const std::vector<std::string>& inputs) {
  refuseInputAsOutput(option, dir, inputs);
  for (const std::string& name : names) {
    const std::string p = (fs::path(dir) / name).string();
    for (const std::string& in : inputs)
      if (!in.empty() && sameFile(p, in))
        throw InputError(option + ": '" + collision::printable(dir) + "' would overwrite " + collision::printable(in) +
                         ", an input of this command");
  }
}

}  // namespace sca::runner
