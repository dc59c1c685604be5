#pragma once
// Opening an input file safely: every file sca reads goes through here. Only a
// regular file (after resolving symlinks) is read; a FIFO, a device, a socket or
// a folder is refused without blocking (opened with O_NONBLOCK, checked with
// fstat on the open descriptor), and each kind of file has a size cap.
#include <cstdint>
#include <string>

namespace sca::collision {

/// The kinds of input file, each with its own size cap (kMaxBytes below).
enum class InputKind {
  target_file,  ///< a target file (YAML)
  manifest,     ///< robot.yaml
  urdf,         ///< a URDF
  sidecar,      ///< a collision sidecar (*.collision.yaml)
  srdf,         ///< an SRDF
  mesh,         ///< a mesh file (STL, COLLADA, OBJ, ...)
  trace,        ///< a run's trace.csv
  summary,      ///< a summary.json
  three_js,     ///< the three.js library inlined by `sca view`
  study,        ///< a study file of `sca sweep`
  episodes,     ///< a batch's episodes.csv (read a row at a time)
  text,         ///< any other small text file sca reads (job lists, markers)
};

constexpr std::uint64_t kMiB = std::uint64_t{1} << 20;
constexpr std::uint64_t kMaxTargetFileBytes = 16 * kMiB;
constexpr std::uint64_t kMaxManifestBytes = 1 * kMiB;
constexpr std::uint64_t kMaxUrdfBytes = 16 * kMiB;
constexpr std::uint64_t kMaxSidecarBytes = 16 * kMiB;
constexpr std::uint64_t kMaxSrdfBytes = 16 * kMiB;
constexpr std::uint64_t kMaxMeshBytes = 256 * kMiB;
constexpr std::uint64_t kMaxTraceBytes = 256 * kMiB;
constexpr std::uint64_t kMaxSummaryBytes = 16 * kMiB;
constexpr std::uint64_t kMaxThreeJsBytes = 16 * kMiB;
constexpr std::uint64_t kMaxStudyBytes = 1 * kMiB;
constexpr std::uint64_t kMaxEpisodesBytes = 16384 * kMiB;
constexpr std::uint64_t kMaxTextBytes = 64 * kMiB;

/// The cap of `kind` in bytes, and its name in messages ("a URDF").
std::uint64_t maxBytes(InputKind kind);
const char* kindName(InputKind kind);

enum class InputStatus {
  ok,           ///< a regular file within its cap (read into `text` by readInputFile)
  cannot_open,  ///< it does not exist or cannot be opened: the caller words its own message
  refused,      ///< not a regular file, or too large: `problem` is the whole one-line message
};

struct InputCheck {
  InputStatus status = InputStatus::ok;
  std::string problem;  ///< "PATH: not a regular file (fifo)", "PATH: larger than the 16 MB limit for a URDF"
  int error = 0;        ///< errno of a failed open (cannot_open)
};

/// Checks `path` without reading it: the file a library opens by name (assimp,
/// the episodes.csv read a row at a time).
InputCheck checkInputFile(const std::string& path, InputKind kind);
/// Checks `path` and reads the whole file into `text` (a file that grows past
/// its cap while being read is refused too).
InputCheck readInputFile(const std::string& path, InputKind kind, std::string& text);

}  // namespace sca::collision
