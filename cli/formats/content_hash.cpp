#include <sca/runner/content_hash.hpp>
#include <sca/runner/input_error.hpp>

#include <cstdio>
#include <fstream>

namespace sca::runner {

unsigned long long fnv1a64(const std::string& bytes, unsigned long long h) {
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::string contentHash(const std::vector<std::string>& files) {
  unsigned long long h = 0xcbf29ce484222325ULL;
  for (const std::string& f : files) {
    std::ifstream in(f, std::ios::binary);
    if (!in) throw InputError(f + ": cannot open file");
    std::string bytes;
    char buf[1 << 16];
    unsigned long long size = 0;
    std::string all;
    while (in.read(buf, sizeof buf) || in.gcount() > 0) {
      const std::string chunk(buf, static_cast<std::size_t>(in.gcount()));
      size += chunk.size();
      all += chunk;
    }
    if (in.bad()) throw InputError(f + ": cannot read file");
    for (int b = 0; b < 8; ++b) bytes += static_cast<char>((size >> (8 * b)) & 0xffU);
    h = fnv1a64(bytes, h);
    h = fnv1a64(all, h);
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", h);
  return hex;
}

}  // namespace sca::runner
