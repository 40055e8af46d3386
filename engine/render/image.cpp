// RGB raster operations and PNG through libpng's simplified API (png_image), which reports errors
// in the struct instead of longjmp, so no C++ frame is ever jumped over (see image.hpp).
#include "engine/render/image.hpp"

#include <png.h>

#include <algorithm>
#include <cstring>
#include <fstream>

namespace uvdose::render {
namespace {

// RAII for a png_image: png_image_free releases whatever libpng allocated inside it.
class PngImage {
 public:
  PngImage() {
    std::memset(&image_, 0, sizeof image_);
    image_.version = PNG_IMAGE_VERSION;
  }
  ~PngImage() { png_image_free(&image_); }
  PngImage(const PngImage&) = delete;
  PngImage& operator=(const PngImage&) = delete;
  png_image* get() { return &image_; }
  std::string message() const { return image_.message; }

 private:
  png_image image_;
};

}  // namespace

Image::Image(int width, int height, Rgb8 fill)
    : width_px(std::max(0, width)), height_px(std::max(0, height)), rgb(std::size_t(width_px) * height_px * 3) {
  for (std::size_t i = 0; i < rgb.size(); i += 3) std::copy(fill.begin(), fill.end(), rgb.begin() + std::ptrdiff_t(i));
}

Rgb8 Image::at(int x, int y) const {
  const std::size_t i = (std::size_t(y) * width_px + x) * 3;
  return {rgb[i], rgb[i + 1], rgb[i + 2]};
}

void Image::set(int x, int y, Rgb8 colour) {
  if (!contains(x, y)) return;
  const std::size_t i = (std::size_t(y) * width_px + x) * 3;
  rgb[i] = colour[0], rgb[i + 1] = colour[1], rgb[i + 2] = colour[2];
}

void Image::fill_rect(int x, int y, int width, int height, Rgb8 colour) {
  const int x0 = std::max(0, x), y0 = std::max(0, y);
  const int x1 = std::min(width_px, x + width), y1 = std::min(height_px, y + height);
  for (int yy = y0; yy < y1; ++yy)
    for (int xx = x0; xx < x1; ++xx) set(xx, yy, colour);
}

void Image::blit(const Image& source, int x, int y) {
  for (int yy = 0; yy < source.height_px; ++yy) {
    const int ty = y + yy;
    if (ty < 0 || ty >= height_px) continue;
    const int x0 = std::max(0, -x), x1 = std::min(source.width_px, width_px - x);
    if (x1 <= x0) continue;
    std::memcpy(&rgb[(std::size_t(ty) * width_px + x + x0) * 3], &source.rgb[(std::size_t(yy) * source.width_px + x0) * 3],
                std::size_t(x1 - x0) * 3);
  }
}

Result<std::string> encode_png(const Image& image) {
  if (image.width_px <= 0 || image.height_px <= 0 || image.rgb.size() != std::size_t(image.width_px) * image.height_px * 3)
    return make_error("png: the image is empty or its pixel buffer has the wrong size");
  PngImage png;
  png.get()->width = png_uint_32(image.width_px);
  png.get()->height = png_uint_32(image.height_px);
  png.get()->format = PNG_FORMAT_RGB;
  const png_int_32 stride = png_int_32(image.width_px * 3);
  png_alloc_size_t bytes = 0;
  // First call sizes the output, the second fills it (libpng's documented two-pass use).
  if (!png_image_write_to_memory(png.get(), nullptr, &bytes, 0, image.rgb.data(), stride, nullptr))
    return make_error("png: cannot encode: " + png.message());
  std::string out(bytes, '\0');
  if (!png_image_write_to_memory(png.get(), out.data(), &bytes, 0, image.rgb.data(), stride, nullptr))
    return make_error("png: cannot encode: " + png.message());
  out.resize(bytes);
  return out;
}

Result<Image> decode_png(std::string_view png_bytes) {
  PngImage png;
  if (!png_image_begin_read_from_memory(png.get(), png_bytes.data(), png_bytes.size()))
    return make_error("png: cannot read: " + png.message());
  png.get()->format = PNG_FORMAT_RGB;
  Image image(int(png.get()->width), int(png.get()->height), {0, 0, 0});
  const png_color black{0, 0, 0};
  if (!png_image_finish_read(png.get(), &black, image.rgb.data(), png_int_32(image.width_px * 3), nullptr))
    return make_error("png: cannot decode: " + png.message());
  return image;
}

Status write_bytes(const std::string& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary);
  if (!out) return make_error(path + ": cannot open for writing");
  out.write(bytes.data(), std::streamsize(bytes.size()));
  out.close();
  if (!out) return make_error(path + ": write failed");
  return Ok{};
}

}  // namespace uvdose::render
