// An 8-bit RGB raster for renders and figures, with PNG encoding and decoding through libpng
// (in memory: the daemon serves maps from memory; files are those bytes written out).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "common/result.hpp"
#include "engine/render/colormap.hpp"

namespace uvdose::render {

struct Image {
  int width_px = 0;
  int height_px = 0;
  std::vector<std::uint8_t> rgb;  // row-major, top row first, 3 bytes per pixel

  Image() = default;
  Image(int width, int height, Rgb8 fill);

  bool contains(int x, int y) const { return x >= 0 && y >= 0 && x < width_px && y < height_px; }
  Rgb8 at(int x, int y) const;
  void set(int x, int y, Rgb8 colour);  // outside the image: ignored (text and bars may clip)
  void fill_rect(int x, int y, int width, int height, Rgb8 colour);
  void blit(const Image& source, int x, int y);  // copies `source` with its top-left at (x, y)
};

// PNG bytes of `image` (8-bit RGB). Errors carry libpng's message.
Result<std::string> encode_png(const Image& image);
// Decodes any PNG libpng reads into 8-bit RGB (alpha composited on black). Used by tests and tools.
Result<Image> decode_png(std::string_view png_bytes);
// Writes `bytes` to `path` (binary); the error names the path.
Status write_bytes(const std::string& path, std::string_view bytes);

}  // namespace uvdose::render
