#pragma once
// Small text helpers shared by the writers: exact number formatting, CSV
// fields, files written under a temporary name and renamed when complete.
#include <sca/collision/input_file.hpp>
#include <sca/collision/output_file.hpp>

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

/// A file written under a fresh temporary name in its folder and renamed to
/// its name by commit(), so readers never see a half-written file; removed when
/// not committed. A failed write throws WriteError (exit code 3).
using AtomicFile = collision::AtomicOutput;
using WriteError = collision::WriteError;

/// The whole input file `path`, read through collision::readInputFile (a regular
/// file within the cap of `kind`, never blocking). Throws InputError: the
/// helper's one-line message when it refuses the file, `cannot_open` when the
/// file cannot be opened.
std::string readInput(const std::string& path, collision::InputKind kind, const std::string& cannot_open);
/// The same check without reading, for a file then opened by name.
void checkInput(const std::string& path, collision::InputKind kind, const std::string& cannot_open);

/// Writes the whole `text` to `path` atomically.
void writeFileAtomic(const std::string& path, const std::string& text);

/// Checks that `dir` can become an output folder (absent, or an existing
/// folder) without creating anything; throws InputError otherwise.
void checkOutputDir(const std::string& dir, const std::string& option = "--out");
/// Creates `dir` (and parents). Call only after every input was validated.
void createOutputDir(const std::string& dir);

}  // namespace sca::runner
