#include <sca/collision/input_file.hpp>
#include <sca/collision/utf8.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>

namespace sca::collision {

std::uint64_t maxBytes(InputKind kind) {
  switch (kind) {
    case InputKind::target_file: return kMaxTargetFileBytes;
    case InputKind::manifest: return kMaxManifestBytes;
    case InputKind::urdf: return kMaxUrdfBytes;
    case InputKind::sidecar: return kMaxSidecarBytes;
    case InputKind::srdf: return kMaxSrdfBytes;
    case InputKind::mesh: return kMaxMeshBytes;
    case InputKind::trace: return kMaxTraceBytes;
    case InputKind::summary: return kMaxSummaryBytes;
    case InputKind::three_js: return kMaxThreeJsBytes;
    case InputKind::study: return kMaxStudyBytes;
    case InputKind::episodes: return kMaxEpisodesBytes;
    case InputKind::text: return kMaxTextBytes;
  }
  return kMaxTextBytes;
}

const char* kindName(InputKind kind) {
  switch (kind) {
    case InputKind::target_file: return "a target file";
    case InputKind::manifest: return "a robot.yaml";
    case InputKind::urdf: return "a URDF";
    case InputKind::sidecar: return "a collision sidecar";
    case InputKind::srdf: return "an SRDF";
    case InputKind::mesh: return "a mesh";
    case InputKind::trace: return "a trace";
    case InputKind::summary: return "a summary";
    case InputKind::three_js: return "three.js";
    case InputKind::study: return "a study file";
    case InputKind::episodes: return "an episodes.csv";
    case InputKind::text: return "a text file";
  }
  return "a text file";
}

namespace {

const char* typeName(mode_t mode) {
  if (S_ISFIFO(mode)) return "fifo";
  if (S_ISCHR(mode)) return "character device";
  if (S_ISBLK(mode)) return "block device";
  if (S_ISSOCK(mode)) return "socket";
  if (S_ISDIR(mode)) return "folder";
  return "special file";
}

struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

std::string tooLarge(const std::string& path, InputKind kind) {
  return printable(path) + ": larger than the " + std::to_string(maxBytes(kind) / kMiB) + " MB limit for " +
         kindName(kind);
}

/// Opens `path` without blocking (a FIFO opens at once with O_NONBLOCK) and
/// checks the open descriptor: a regular file within the cap of `kind`.
InputCheck openChecked(const std::string& path, InputKind kind, Fd& f) {
  InputCheck c;
  // stat first (through symlinks): a socket cannot be opened at all; name what it is.
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    c.status = InputStatus::refused;
    c.problem = printable(path) + ": not a regular file (" + typeName(st.st_mode) + ")";
    return c;
  }
  f.fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (f.fd < 0) {
    c.status = InputStatus::cannot_open;
    c.error = errno;
    return c;
  }
  if (::fstat(f.fd, &st) != 0 || !S_ISREG(st.st_mode)) {  // swapped after the stat above
    c.status = InputStatus::refused;
    c.problem = printable(path) + ": not a regular file (" + typeName(st.st_mode) + ")";
    return c;
  }
  if (static_cast<std::uint64_t>(st.st_size) > maxBytes(kind)) {
    c.status = InputStatus::refused;
    c.problem = tooLarge(path, kind);
  }
  return c;
}

}  // namespace

InputCheck checkInputFile(const std::string& path, InputKind kind) {
  Fd f;
  return openChecked(path, kind, f);
}

InputCheck readInputFile(const std::string& path, InputKind kind, std::string& text) {
  text.clear();
  Fd f;
  InputCheck c = openChecked(path, kind, f);
  if (c.status != InputStatus::ok) return c;
  const std::uint64_t cap = maxBytes(kind);
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(f.fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      c.status = InputStatus::cannot_open;
      c.error = errno;
      text.clear();
      return c;
    }
    if (n == 0) break;
    if (text.size() + static_cast<std::size_t>(n) > cap) {
      c.status = InputStatus::refused;
      c.problem = tooLarge(path, kind);
      text.clear();
      return c;
    }
    text.append(buf, static_cast<std::size_t>(n));
  }
  return c;
}

}  // namespace sca::collision
