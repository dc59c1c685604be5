#pragma once
// A small PNG decoder for the screenshots of headless Chromium: 8-bit RGB or
// RGBA, not interlaced (what Chromium writes), inflated with zlib. Other
// formats throw, so a changed screenshot format fails loudly, not silently.
#include <zlib.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

namespace sca::testing {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  ///< row-major, 3 bytes per pixel
  const std::uint8_t* at(int x, int y) const { return &rgb[3 * (static_cast<std::size_t>(y) * width + x)]; }
};

inline Image decodePng(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::vector<std::uint8_t> f((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  static const std::uint8_t sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (f.size() < 8 || !std::equal(sig, sig + 8, f.begin())) throw std::runtime_error(path + ": not a PNG");
  auto be32 = [&](std::size_t i) {
    return (std::uint32_t(f[i]) << 24) | (std::uint32_t(f[i + 1]) << 16) | (std::uint32_t(f[i + 2]) << 8) | f[i + 3];
  };
  Image img;
  int channels = 0;
  std::vector<std::uint8_t> idat;
  for (std::size_t i = 8; i + 12 <= f.size();) {
    const std::uint32_t len = be32(i);
    const std::string type(f.begin() + static_cast<long>(i) + 4, f.begin() + static_cast<long>(i) + 8);
    if (i + 12 + len > f.size()) throw std::runtime_error(path + ": truncated chunk " + type);
    const std::uint8_t* d = &f[i + 8];
    if (type == "IHDR") {
      img.width = static_cast<int>(be32(i + 8));
      img.height = static_cast<int>(be32(i + 12));
      const int depth = d[8], color = d[9], interlace = d[12];
      if (depth != 8 || (color != 2 && color != 6) || interlace != 0)
        throw std::runtime_error(path + ": unsupported PNG (depth " + std::to_string(depth) + ", colour type " +
                                 std::to_string(color) + ", interlace " + std::to_string(interlace) + ")");
      channels = color == 2 ? 3 : 4;
    } else if (type == "IDAT") {
      idat.insert(idat.end(), d, d + len);
    } else if (type == "IEND") {
      break;
    }
    i += 12 + len;
  }
  if (channels == 0 || img.width <= 0 || img.height <= 0) throw std::runtime_error(path + ": no IHDR");
  const std::size_t stride = static_cast<std::size_t>(img.width) * channels;
  std::vector<std::uint8_t> raw((stride + 1) * img.height);
  uLongf raw_len = static_cast<uLongf>(raw.size());
  if (uncompress(raw.data(), &raw_len, idat.data(), static_cast<uLong>(idat.size())) != Z_OK || raw_len != raw.size())
    throw std::runtime_error(path + ": bad image data");
  // Undo the per-row filters (PNG spec, section 9).
  std::vector<std::uint8_t> px(stride * img.height);
  for (int y = 0; y < img.height; ++y) {
    const std::uint8_t filter = raw[y * (stride + 1)];
    const std::uint8_t* src = &raw[y * (stride + 1) + 1];
    std::uint8_t* row = &px[y * stride];
    const std::uint8_t* up = y ? &px[(y - 1) * stride] : nullptr;
    for (std::size_t x = 0; x < stride; ++x) {
      const int a = x >= static_cast<std::size_t>(channels) ? row[x - channels] : 0;
      const int b = up ? up[x] : 0;
      const int c = (up && x >= static_cast<std::size_t>(channels)) ? up[x - channels] : 0;
      int pred = 0;
      switch (filter) {
        case 0: pred = 0; break;
        case 1: pred = a; break;
        case 2: pred = b; break;
        case 3: pred = (a + b) / 2; break;
        case 4: {
          const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
          pred = (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
          break;
        }
        default: throw std::runtime_error(path + ": bad filter " + std::to_string(filter));
      }
      row[x] = static_cast<std::uint8_t>(src[x] + pred);
    }
  }
  img.rgb.resize(static_cast<std::size_t>(img.width) * img.height * 3);
  for (std::size_t p = 0; p < static_cast<std::size_t>(img.width) * img.height; ++p)
    for (int k = 0; k < 3; ++k) img.rgb[3 * p + k] = px[p * channels + k];
  return img;
}

}  // namespace sca::testing
