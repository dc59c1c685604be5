#pragma once
// Small text helpers shared by the writers: exact number formatting, CSV
// fields, files written under a temporary name and renamed when complete.
#include <fstream>
#include <string>
#include <vector>

namespace sca::runner {

/// Shortest text that parses back to exactly `v` ("nan", "inf", "-inf" for non-finite).
void appendNumber(std::string& out, double v);
void appendNumber(std::string& out, long v);
std::string numberText(double v);

/// Appends `field` to `out`, quoted per RFC 4180 when it holds ',', '"' or a newline.
void appendCsvField(std::string& out, const std::string& field);
/// Splits one CSV line (RFC 4180 quoting, no embedded newlines).
std::vector<std::string> splitCsvLine(const std::string& line);

/// Parses a whole string as a double / integer; false when it is not one.
bool parseDouble(const std::string& s, double& v);
bool parseLong(const std::string& s, long& v);

/// A file written as `<dir>/.<name>.tmp` and renamed to its name by commit(),
/// so readers never see a half-written file. Removed when not committed.
class AtomicFile {
 public:
  explicit AtomicFile(const std::string& path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  std::ofstream& stream() { return out_; }
  void commit();  ///< throws std::runtime_error on an I/O error

 private:
  std::string path_, tmp_;
  std::ofstream out_;
  bool committed_ = false;
};

/// Writes the whole `text` to `path` atomically.
void writeFileAtomic(const std::string& path, const std::string& text);

/// Checks that `dir` can become an output folder (absent, or an existing
/// folder) without creating anything; throws InputError otherwise.
void checkOutputDir(const std::string& dir, const std::string& option = "--out");
/// Creates `dir` (and parents). Call only after every input was validated.
void createOutputDir(const std::string& dir);

}  // namespace sca::runner
