#pragma once
// A content hash of the files that shape a run (robot.yaml, URDF, sidecar,
// SRDF, target file), recorded in summary.json so that `sca merge` refuses
// shards computed from different files under the same names.
#include <string>
#include <vector>

namespace sca::runner {

/// FNV-1a 64 over, per file in order, its byte count (8 bytes, little endian)
/// and its bytes; 16 lower-case hex digits. A file that cannot be read
/// throws InputError naming it.
std::string contentHash(const std::vector<std::string>& files);

/// FNV-1a 64 of `bytes`, continuing from `h` (the offset basis by default).
unsigned long long fnv1a64(const std::string& bytes, unsigned long long h = 0xcbf29ce484222325ULL);

}  // namespace sca::runner
