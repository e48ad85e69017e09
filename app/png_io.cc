#include "app/png_io.h"

#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include <png.h>

namespace ipsim::app {
namespace {

struct FileCloser {
  void operator()(std::FILE* file) const {
    if (file) std::fclose(file);
  }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

/// Writes rows of `bit_depth` samples with libpng; `rows[i]` points at row i (top first).
void WritePng(const std::string& path, int width, int height, int color_type, int bit_depth,
              const std::vector<const png_byte*>& rows) {
  File file(std::fopen(path.c_str(), "wb"));
  if (!file) throw std::runtime_error("cannot write " + path);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, &info);
    throw std::runtime_error("libpng cannot start writing " + path);
  }
  // libpng reports errors by longjmp; nothing with a destructor lives between here and the end.
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw std::runtime_error("libpng failed writing " + path);
  }
  png_init_io(png, file.get());
  png_set_IHDR(png, info, width, height, bit_depth, color_type, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  // No time stamp or other varying chunk: the same image gives the same bytes.
  png_write_info(png, info);
  for (const png_byte* row : rows) png_write_row(png, row);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
}

}  // namespace

void WriteRgbPng(const std::string& path, int width, int height,
                 const std::vector<std::uint8_t>& rgb) {
  if (width <= 0 || height <= 0 || rgb.size() != static_cast<size_t>(width) * height * 3)
    throw std::runtime_error(path + ": colour image size does not match its buffer");
  std::vector<const png_byte*> rows(height);
  for (int v = 0; v < height; ++v) rows[v] = rgb.data() + static_cast<size_t>(v) * width * 3;
  WritePng(path, width, height, PNG_COLOR_TYPE_RGB, 8, rows);
}

void WriteDepthPng(const std::string& path, int width, int height,
                   const std::vector<float>& depth_m) {
  if (width <= 0 || height <= 0 || depth_m.size() != static_cast<size_t>(width) * height)
    throw std::runtime_error(path + ": depth image size does not match its buffer");
  // PNG stores 16-bit samples big-endian.
  std::vector<png_byte> bytes(depth_m.size() * 2);
  for (size_t i = 0; i < depth_m.size(); ++i) {
    const float d = depth_m[i];
    const double mm = std::isfinite(d) && d > 0.0f ? std::round(d * 1000.0) : 0.0;
    const std::uint16_t value = mm > 65535.0 ? 0 : static_cast<std::uint16_t>(mm);
    bytes[2 * i] = static_cast<png_byte>(value >> 8);
    bytes[2 * i + 1] = static_cast<png_byte>(value & 0xff);
  }
  std::vector<const png_byte*> rows(height);
  for (int v = 0; v < height; ++v) rows[v] = bytes.data() + static_cast<size_t>(v) * width * 2;
  WritePng(path, width, height, PNG_COLOR_TYPE_GRAY, 16, rows);
}

std::vector<std::uint8_t> ReadRgbPng(const std::string& path, int* width, int* height) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str()))
    throw std::runtime_error("cannot read " + path + ": " + image.message);
  image.format = PNG_FORMAT_RGB;  // 8-bit sRGB in, 8-bit out: no gamma conversion.
  std::vector<std::uint8_t> pixels(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, pixels.data(), 0, nullptr)) {
    png_image_free(&image);
    throw std::runtime_error("cannot read " + path + ": " + image.message);
  }
  *width = static_cast<int>(image.width);
  *height = static_cast<int>(image.height);
  return pixels;
}

std::vector<std::uint16_t> ReadDepthPngMillimetres(const std::string& path, int* width,
                                                   int* height) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str()))
    throw std::runtime_error("cannot read " + path + ": " + image.message);
  image.format = PNG_FORMAT_LINEAR_Y;  // 16-bit grey, host byte order.
  std::vector<std::uint16_t> pixels(PNG_IMAGE_SIZE(image) / 2);
  // The simplified API would gamma-convert 8-bit input; ours is 16-bit linear already.
  if (!png_image_finish_read(&image, nullptr, pixels.data(), 0, nullptr)) {
    png_image_free(&image);
    throw std::runtime_error("cannot read " + path + ": " + image.message);
  }
  *width = static_cast<int>(image.width);
  *height = static_cast<int>(image.height);
  return pixels;
}

}  // namespace ipsim::app
