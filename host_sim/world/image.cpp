// Image decoding for map_server worlds: Netpbm (P2/P3/P5/P6), PNG (libpng simplified API) and
// uncompressed BMP.
#include <png.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "hm/sim/sim_error.hpp"
#include "hm/sim/world.hpp"

namespace hm {
namespace sim {
namespace {

// Largest image accepted, in pixels (2^25, e.g. 5792 x 5792; a 4000 x 4000 map is 16 M). Checked
// before any buffer is sized from a header, so a forged header cannot ask for gigabytes.
constexpr uint64_t kMaxImagePixels = uint64_t(1) << 25;

void check_image_size(uint64_t w, uint64_t h, const std::string& path) {
  if (w * h > kMaxImagePixels)
    throw SimError(path, "image too large: " + std::to_string(w) + "x" + std::to_string(h) +
                             " pixels (limit " + std::to_string(kMaxImagePixels) + ")");
}

std::vector<uint8_t> read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SimError(path, "cannot open image file");
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// ---- Netpbm ----

struct PnmCursor {
  const std::vector<uint8_t>& bytes;
  size_t pos;
  const std::string& path;

  void skip_space_and_comments() {
    while (pos < bytes.size()) {
      if (bytes[pos] == '#') {
        while (pos < bytes.size() && bytes[pos] != '\n') ++pos;
      } else if (bytes[pos] == ' ' || bytes[pos] == '\t' || bytes[pos] == '\n' ||
                 bytes[pos] == '\r' || bytes[pos] == '\v' || bytes[pos] == '\f') {
        ++pos;
      } else {
        return;
      }
    }
  }
  long number(const char* what) {
    skip_space_and_comments();
    if (pos >= bytes.size()) throw SimError(path, std::string("truncated image: no ") + what);
    long v = 0;
    size_t digits = 0;
    while (pos < bytes.size() && bytes[pos] >= '0' && bytes[pos] <= '9') {
      v = v * 10 + (bytes[pos] - '0');
      ++pos;
      if (++digits > 9) throw SimError(path, std::string("bad ") + what + " in image header");
    }
    if (digits == 0) throw SimError(path, std::string("bad ") + what + " in image header");
    return v;
  }
};

Image decode_pnm(const std::vector<uint8_t>& bytes, const std::string& path) {
  const char kind = static_cast<char>(bytes[1]);
  const bool ascii = kind == '2' || kind == '3';
  const int channels = (kind == '3' || kind == '6') ? 3 : 1;
  PnmCursor cur{bytes, 2, path};
  const long w = cur.number("width");
  const long h = cur.number("height");
  const long maxval = cur.number("maxval");
  if (w <= 0 || h <= 0)
    throw SimError(path, "bad image size " + std::to_string(w) + "x" + std::to_string(h));
  if (maxval <= 0 || maxval > 65535)
    throw SimError(path, "bad maxval " + std::to_string(maxval) + " (must be 1..65535)");
  check_image_size(static_cast<uint64_t>(w), static_cast<uint64_t>(h), path);
  Image img;
  img.width = static_cast<int>(w);
  img.height = static_cast<int>(h);
  img.channels = channels;
  const size_t n = static_cast<size_t>(w) * static_cast<size_t>(h) * static_cast<size_t>(channels);
  const double scale = 255.0 / static_cast<double>(maxval);
  if (ascii) {
    // Every sample takes at least one byte, so the file size bounds what a truncated file needs.
    img.data.resize(std::min(n, bytes.size()));
    for (size_t i = 0; i < n; ++i) {
      cur.skip_space_and_comments();
      if (cur.pos >= bytes.size())
        throw SimError(path, "truncated image: expected " + std::to_string(n) + " samples, got " +
                                 std::to_string(i));
      const long v = cur.number("sample");
      if (v > maxval) throw SimError(path, "bad sample " + std::to_string(v) + " above maxval");
      if (i >= img.data.size()) img.data.resize(n);
      img.data[i] = static_cast<double>(v) * scale;
    }
    cur.skip_space_and_comments();
    if (cur.pos != bytes.size())
      throw SimError(path, "size mismatch: data continues after " + std::to_string(n) + " samples");
    return img;
  }
  // Binary: exactly one whitespace byte after maxval, then the raster.
  if (cur.pos >= bytes.size()) throw SimError(path, "truncated image: no pixel data");
  const size_t start = cur.pos + 1;
  const size_t bps = maxval > 255 ? 2 : 1;
  const size_t need = n * bps;
  const size_t have = bytes.size() > start ? bytes.size() - start : 0;
  if (have < need)
    throw SimError(path, "truncated image: expected " + std::to_string(need) +
                             " bytes of pixel data, got " + std::to_string(have));
  if (have > need)
    throw SimError(path, "size mismatch: header says " + std::to_string(w) + "x" +
                             std::to_string(h) + " (" + std::to_string(need) +
                             " bytes) but the file has " + std::to_string(have) +
                             " bytes of pixel data");
  img.data.resize(n);
  for (size_t i = 0; i < n; ++i) {
    unsigned v = bytes[start + i * bps];
    if (bps == 2) v = (v << 8) | bytes[start + i * bps + 1];  // Netpbm 16-bit is big-endian
    if (v > static_cast<unsigned>(maxval))
      throw SimError(path, "bad sample " + std::to_string(v) + " above maxval");
    img.data[i] = static_cast<double>(v) * scale;
  }
  return img;
}

// ---- PNG ----

Image decode_png(const std::string& path) {
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, path.c_str()))
    throw SimError(path, std::string("bad PNG: ") + png.message);
  try {
    check_image_size(png.width, png.height, path);
  } catch (const SimError&) {
    png_image_free(&png);
    throw;
  }
  const bool color = (png.format & PNG_FORMAT_FLAG_COLOR) != 0;
  const bool alpha = (png.format & PNG_FORMAT_FLAG_ALPHA) != 0;
  png.format = PNG_FORMAT_RGBA;  // 8 bits per channel; gray is replicated into R, G and B
  std::vector<uint8_t> buf(PNG_IMAGE_SIZE(png));
  if (!png_image_finish_read(&png, nullptr, buf.data(), 0, nullptr)) {
    const std::string msg = png.message;
    png_image_free(&png);
    throw SimError(path, "truncated or corrupt PNG: " + msg);
  }
  Image img;
  img.width = static_cast<int>(png.width);
  img.height = static_cast<int>(png.height);
  img.channels = (color ? 3 : 1) + (alpha ? 1 : 0);
  const size_t px = static_cast<size_t>(img.width) * static_cast<size_t>(img.height);
  img.data.reserve(px * static_cast<size_t>(img.channels));
  for (size_t i = 0; i < px; ++i) {
    const uint8_t* p = &buf[i * 4];
    if (color) {
      img.data.push_back(p[0]);
      img.data.push_back(p[1]);
      img.data.push_back(p[2]);
    } else {
      img.data.push_back(p[0]);
    }
    if (alpha) img.data.push_back(p[3]);
  }
  return img;
}

// ---- BMP (BITMAPINFOHEADER and later, BI_RGB / BI_BITFIELDS-free, 8/24/32 bits) ----

uint32_t le32(const std::vector<uint8_t>& b, size_t at) {
  return uint32_t(b[at]) | (uint32_t(b[at + 1]) << 8) | (uint32_t(b[at + 2]) << 16) |
         (uint32_t(b[at + 3]) << 24);
}
uint16_t le16(const std::vector<uint8_t>& b, size_t at) {
  return static_cast<uint16_t>(b[at] | (b[at + 1] << 8));
}

Image decode_bmp(const std::vector<uint8_t>& bytes, const std::string& path) {
  if (bytes.size() < 54) throw SimError(path, "truncated image: BMP header incomplete");
  const uint32_t data_off = le32(bytes, 10);
  const uint32_t hdr_size = le32(bytes, 14);
  if (hdr_size < 40) throw SimError(path, "unsupported image format (BMP core header)");
  const int32_t w = static_cast<int32_t>(le32(bytes, 18));
  const int32_t h_raw = static_cast<int32_t>(le32(bytes, 22));
  const uint16_t bpp = le16(bytes, 28);
  const uint32_t compression = le32(bytes, 30);
  if (compression != 0)
    throw SimError(path, "unsupported image format (compressed BMP, type " +
                             std::to_string(compression) + ")");
  if (bpp != 8 && bpp != 24 && bpp != 32)
    throw SimError(
        path, "unsupported image format (BMP with " + std::to_string(bpp) + " bits per pixel)");
  const bool top_down = h_raw < 0;
  const int64_t h64 =
      top_down ? -int64_t(h_raw) : int64_t(h_raw);  // INT32_MIN has no int32 negation
  if (w <= 0 || h64 <= 0)
    throw SimError(path, "bad image size " + std::to_string(w) + "x" + std::to_string(h64));
  check_image_size(static_cast<uint64_t>(w), static_cast<uint64_t>(h64), path);
  const int32_t h = static_cast<int32_t>(h64);
  const size_t row_bytes = ((static_cast<size_t>(w) * bpp + 31) / 32) * 4;
  const size_t need = row_bytes * static_cast<size_t>(h);
  if (data_off > bytes.size() || bytes.size() - data_off < need)
    throw SimError(path, "truncated image: expected " + std::to_string(need) +
                             " bytes of pixel data, got " +
                             std::to_string(data_off > bytes.size() ? 0 : bytes.size() - data_off));
  std::vector<uint8_t> palette;
  if (bpp == 8) {
    uint32_t colors = le32(bytes, 46);
    if (colors == 0) colors = 256;
    const size_t pal_at = 14 + hdr_size;
    if (pal_at + colors * 4 > data_off) throw SimError(path, "truncated image: BMP palette");
    palette.assign(bytes.begin() + static_cast<long>(pal_at),
                   bytes.begin() + static_cast<long>(pal_at + colors * 4));
  }
  Image img;
  img.width = w;
  img.height = h;
  img.channels = 3;
  img.data.resize(static_cast<size_t>(w) * static_cast<size_t>(h) * 3);
  for (int32_t row = 0; row < h; ++row) {
    const int32_t file_row = top_down ? row : h - 1 - row;  // BMP stores bottom-up by default
    const size_t base = data_off + static_cast<size_t>(file_row) * row_bytes;
    for (int32_t x = 0; x < w; ++x) {
      uint8_t r, g, b;
      if (bpp == 8) {
        const size_t idx = size_t(bytes[base + static_cast<size_t>(x)]) * 4;
        if (idx + 3 > palette.size()) throw SimError(path, "bad value: BMP palette index");
        b = palette[idx];
        g = palette[idx + 1];
        r = palette[idx + 2];
      } else {
        const size_t at = base + static_cast<size_t>(x) * (bpp / 8);
        b = bytes[at];
        g = bytes[at + 1];
        r = bytes[at + 2];
      }
      double* out =
          &img.data[(static_cast<size_t>(row) * static_cast<size_t>(w) + static_cast<size_t>(x)) *
                    3];
      out[0] = r;
      out[1] = g;
      out[2] = b;
    }
  }
  return img;
}

}  // namespace

Image load_image(const std::string& path) {
  const std::vector<uint8_t> bytes = read_all(path);
  if (bytes.size() < 2) throw SimError(path, "truncated image: file too short");
  if (bytes[0] == 'P' && (bytes[1] == '2' || bytes[1] == '3' || bytes[1] == '5' || bytes[1] == '6'))
    return decode_pnm(bytes, path);
  if (bytes.size() >= 8 && png_sig_cmp(bytes.data(), 0, 8) == 0) return decode_png(path);
  if (bytes[0] == 'B' && bytes[1] == 'M') return decode_bmp(bytes, path);
  throw SimError(path, "unsupported image format (not PGM/PPM, PNG or BMP)");
}

}  // namespace sim
}  // namespace hm

// Notes
// - Samples are kept as doubles on the 0..255 scale so 16-bit PGMs threshold exactly like their
//   8-bit reductions would, and map_server's channel averaging stays exact.
// - A 32-bit BMP's fourth byte is ignored (BI_RGB has no alpha), as SDL_image does.
// - 16-bit PNGs are reduced to 8 bits by libpng's simplified API.
