#pragma once
// Writing an output file safely: every file sca writes is written under a
// fresh temporary name in its own folder (mkstemp: O_EXCL, never a planted
// symlink) and renamed onto its name only after a checked flush, fsync and
// close. On any failure the temporary file is removed and nothing stays under
// the final name; the error is a WriteError, which the CLI maps to exit code 3.
#include <memory>
#include <ostream>
#include <stdexcept>
#include <streambuf>
#include <string>

namespace sca::collision {

/// A failed write ("PATH: write failed: No space left on device").
struct WriteError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A file written as a temporary `<dir>/.<name>.XXXXXX` and renamed to `path`
/// by commit(). Removed when not committed.
class AtomicOutput {
 public:
  explicit AtomicOutput(const std::string& path);  ///< throws WriteError when the temporary cannot be created
  ~AtomicOutput();
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;
  std::ostream& stream() { return out_; }
  void commit();  ///< throws WriteError (the temporary removed)
  const std::string& path() const { return path_; }

 private:
  class Buf;
  std::string path_, tmp_;
  std::unique_ptr<Buf> buf_;
  std::ostream out_;
  bool committed_ = false;
};

/// Writes the whole `text` to `path` through an AtomicOutput.
void writeOutputFile(const std::string& path, const std::string& text);

}  // namespace sca::collision
