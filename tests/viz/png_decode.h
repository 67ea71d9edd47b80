#pragma once
// Minimal PNG decoder for the viz tests (8-bit RGB/RGBA, non-interlaced: what vtkPNGWriter
// writes), with zlib alone, so images are judged independently of VTK.

#include <zlib.h>

#include <array>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace artimate::test {

struct PngImage {
  int width = 0;
  int height = 0;
  std::vector<std::array<unsigned char, 3>> rgb; // row-major, top row first
  const std::array<unsigned char, 3>& at(int x, int y) const {
    return rgb[std::size_t(y) * std::size_t(width) + std::size_t(x)];
  }
};

inline std::uint32_t png_be32(const std::string& s, std::size_t at) {
  return (std::uint32_t(static_cast<unsigned char>(s[at])) << 24) |
         (std::uint32_t(static_cast<unsigned char>(s[at + 1])) << 16) |
         (std::uint32_t(static_cast<unsigned char>(s[at + 2])) << 8) |
         std::uint32_t(static_cast<unsigned char>(s[at + 3]));
}

inline int png_paeth(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  return (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
}

inline PngImage decode_png(const std::string& bytes) {
  static const char kSig[] = "\x89PNG\r\n\x1a\n";
  if (bytes.size() < 8 || bytes.compare(0, 8, std::string(kSig, 8)) != 0) {
    throw std::runtime_error("not a PNG signature");
  }
  PngImage img;
  int channels = 0;
  std::string idat;
  for (std::size_t at = 8; at + 12 <= bytes.size();) {
    const std::uint32_t len = png_be32(bytes, at);
    const std::string type = bytes.substr(at + 4, 4);
    const std::string data = bytes.substr(at + 8, len);
    if (type == "IHDR") {
      img.width = static_cast<int>(png_be32(data, 0));
      img.height = static_cast<int>(png_be32(data, 4));
      const int depth = static_cast<unsigned char>(data[8]);
      const int colour = static_cast<unsigned char>(data[9]);
      const int interlace = static_cast<unsigned char>(data[12]);
      if (depth != 8 || (colour != 2 && colour != 6) || interlace != 0) {
        throw std::runtime_error("unsupported PNG variant");
      }
      channels = colour == 2 ? 3 : 4;
    } else if (type == "IDAT") {
      idat += data;
    } else if (type == "IEND") {
      break;
    }
    at += 12 + len;
  }
  if (img.width <= 0 || img.height <= 0 || channels == 0) {
    throw std::runtime_error("PNG without a valid IHDR");
  }
  const std::size_t stride = std::size_t(img.width) * channels;
  std::vector<unsigned char> raw((stride + 1) * std::size_t(img.height));
  uLongf raw_len = static_cast<uLongf>(raw.size());
  if (uncompress(raw.data(), &raw_len, reinterpret_cast<const Bytef*>(idat.data()),
                 static_cast<uLong>(idat.size())) != Z_OK ||
      raw_len != raw.size()) {
    throw std::runtime_error("IDAT does not inflate to the image size");
  }
  std::vector<unsigned char> prev(stride, 0), cur(stride);
  img.rgb.resize(std::size_t(img.width) * std::size_t(img.height));
  for (int y = 0; y < img.height; ++y) {
    const unsigned char* line = raw.data() + std::size_t(y) * (stride + 1);
    const int filter = line[0];
    for (std::size_t i = 0; i < stride; ++i) {
      const int a = i >= std::size_t(channels) ? cur[i - channels] : 0;
      const int b = prev[i];
      const int c = i >= std::size_t(channels) ? prev[i - channels] : 0;
      int v = line[1 + i];
      switch (filter) {
      case 0: break;
      case 1: v += a; break;
      case 2: v += b; break;
      case 3: v += (a + b) / 2; break;
      case 4: v += png_paeth(a, b, c); break;
      default: throw std::runtime_error("bad PNG filter");
      }
      cur[i] = static_cast<unsigned char>(v & 0xff);
    }
    for (int x = 0; x < img.width; ++x) {
      const unsigned char* p = cur.data() + std::size_t(x) * channels;
      img.rgb[std::size_t(y) * img.width + x] = {p[0], p[1], p[2]};
    }
    std::swap(prev, cur);
  }
  return img;
}

} // namespace artimate::test
