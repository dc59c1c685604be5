// The test's PNG decoder against an independent encoder: images written with
// each of the five row filters (and RGB / RGBA) decode to the same pixels.
#include "png_decode.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cstdio>
#include <filesystem>
#include <random>

namespace sca::testing {
namespace {

void put32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<std::uint8_t>(v >> s));
}
void chunk(std::vector<std::uint8_t>& out, const char* type, const std::vector<std::uint8_t>& data) {
  put32(out, static_cast<std::uint32_t>(data.size()));
  std::vector<std::uint8_t> body(type, type + 4);
  body.insert(body.end(), data.begin(), data.end());
  out.insert(out.end(), body.begin(), body.end());
  put32(out, static_cast<std::uint32_t>(crc32(0, body.data(), static_cast<uInt>(body.size()))));
}

/// Encodes rgb (3 bytes per pixel) with `channels` 3 or 4, row y using filter y % 5.
std::vector<std::uint8_t> encode(int w, int h, const std::vector<std::uint8_t>& rgb, int channels) {
  const std::size_t stride = static_cast<std::size_t>(w) * channels;
  std::vector<std::uint8_t> px(stride * h);
  for (int p = 0; p < w * h; ++p)
    for (int k = 0; k < channels; ++k) px[p * channels + k] = k < 3 ? rgb[3 * p + k] : static_cast<std::uint8_t>(200 + p % 50);
  std::vector<std::uint8_t> raw;
  for (int y = 0; y < h; ++y) {
    const int f = y % 5;
    raw.push_back(static_cast<std::uint8_t>(f));
    for (std::size_t x = 0; x < stride; ++x) {
      const int v = px[y * stride + x];
      const int a = x >= static_cast<std::size_t>(channels) ? px[y * stride + x - channels] : 0;
      const int b = y ? px[(y - 1) * stride + x] : 0;
      const int c = (y && x >= static_cast<std::size_t>(channels)) ? px[(y - 1) * stride + x - channels] : 0;
      int pred = 0;
      if (f == 1) pred = a;
      if (f == 2) pred = b;
      if (f == 3) pred = (a + b) >> 1;
      if (f == 4) {
        const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
        pred = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      }
      raw.push_back(static_cast<std::uint8_t>((v - pred) & 0xff));
    }
  }
  uLongf zlen = compressBound(static_cast<uLong>(raw.size()));
  std::vector<std::uint8_t> z(zlen);
  compress(z.data(), &zlen, raw.data(), static_cast<uLong>(raw.size()));
  z.resize(zlen);
  std::vector<std::uint8_t> out = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<std::uint8_t> ihdr;
  put32(ihdr, static_cast<std::uint32_t>(w));
  put32(ihdr, static_cast<std::uint32_t>(h));
  ihdr.insert(ihdr.end(), {8, static_cast<std::uint8_t>(channels == 3 ? 2 : 6), 0, 0, 0});
  chunk(out, "IHDR", ihdr);
  // Two IDAT chunks: the decoder must join them.
  const std::size_t half = z.size() / 2;
  chunk(out, "IDAT", std::vector<std::uint8_t>(z.begin(), z.begin() + static_cast<long>(half)));
  chunk(out, "IDAT", std::vector<std::uint8_t>(z.begin() + static_cast<long>(half), z.end()));
  chunk(out, "IEND", {});
  return out;
}

TEST(PngDecode, RoundTripsEveryFilter) {
  const int w = 37, h = 23;
  std::mt19937 rng(7);
  std::vector<std::uint8_t> rgb(3 * w * h);
  for (std::size_t i = 0; i < rgb.size(); ++i)  // smooth and noisy parts: the filters matter
    rgb[i] = static_cast<std::uint8_t>(i < rgb.size() / 2 ? (i * 7) % 256 : rng() % 256);
  for (int channels : {3, 4}) {
    const auto bytes = encode(w, h, rgb, channels);
    const auto path = std::filesystem::temp_directory_path() / ("sca-png-" + std::to_string(channels) + ".png");
    { std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), static_cast<long>(bytes.size())); }
    const Image img = decodePng(path.string());
    std::filesystem::remove(path);
    EXPECT_EQ(img.width, w);
    EXPECT_EQ(img.height, h);
    EXPECT_EQ(img.rgb, rgb) << channels << " channels";
  }
}

TEST(PngDecode, RejectsWhatItCannotRead) {
  const auto path = std::filesystem::temp_directory_path() / "sca-png-bad.png";
  { std::ofstream(path, std::ios::binary) << "GIF89a not a png"; }
  EXPECT_THROW(decodePng(path.string()), std::runtime_error);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace sca::testing
