// Zone pictures: a BodyRenderer trace per view coloured by zone, and a legend panel drawn with the
// bitmap font; one pixel scale for all views, so sizes compare across the views of one picture.
#include "engine/render/zone_render.hpp"

#include <cmath>

#include "engine/render/bitmap_font.hpp"

namespace uvdose::render {

Rgb8 zone_colour(std::size_t index) {
  const double hue = std::fmod(double(index) * 137.508, 360.0) / 60.0;
  const double light = index % 2 ? 0.55 : 0.8;
  const double c = light, x = c * (1 - std::abs(std::fmod(hue, 2.0) - 1)), m = 0.12;
  double r = 0, g = 0, b = 0;
  switch (int(hue)) {
    case 0: r = c, g = x; break;
    case 1: r = x, g = c; break;
    case 2: g = c, b = x; break;
    case 3: g = x, b = c; break;
    case 4: r = x, b = c; break;
    default: r = c, b = x; break;
  }
  auto to8 = [&](double v) { return std::uint8_t(std::lround(255 * std::min(1.0, v + m))); };
  return {to8(r), to8(g), to8(b)};
}

Result<std::string> render_zone_png(const geometry::Mesh& mesh, std::span<const View> views,
                                    const ZoneRenderOptions& options) {
  if (views.empty()) return make_error("zone render: no views");
  auto renderer = BodyRenderer::create(mesh, options.threads);
  if (!renderer) return renderer.error();
  std::vector<Rgb8> colours(mesh.vertex_count());
  for (std::size_t v = 0; v < colours.size(); ++v) colours[v] = zone_colour(mesh.vertex_zone[v]);
  BodyRenderOptions ro;
  ro.width_px = options.view_width_px;
  ro.height_px = options.view_height_px;
  ro.threads = options.threads;
  const double mpp = renderer->fit_metres_per_pixel(views, ro.width_px, ro.height_px);

  std::vector<char> present(mesh.zone_names.size(), 0);
  for (auto z : mesh.vertex_zone) present[z] = 1;
  const int scale = std::max(1, options.view_height_px / 500);
  const int row_px = (kGlyphHeightPx + 4) * scale;
  const int title_px = (kGlyphHeightPx + 10) * scale;
  std::size_t longest = 0, shown = 0;
  for (std::size_t z = 0; z < present.size(); ++z)
    if (present[z]) longest = std::max(longest, mesh.zone_names[z].size()), ++shown;
  const int rows_per_column = std::max(1, (options.view_height_px - 8 * scale) / row_px);
  const int columns = int((shown + rows_per_column - 1) / rows_per_column);
  const int column_px = (12 + int(longest) * kGlyphAdvancePx + 8) * scale;
  const int width = int(views.size()) * ro.width_px + columns * column_px;
  const Rgb8 bg = background_colour(false), fg = foreground_colour(false);
  Image figure(width, title_px + ro.height_px, bg);
  draw_text(figure, 6 * scale, 5 * scale, options.title, fg, scale);
  for (std::size_t i = 0; i < views.size(); ++i) {
    figure.blit(renderer->render(views[i], colours, ro, mpp), int(i) * ro.width_px, title_px);
    draw_view_labels(figure, views[i], int(i) * ro.width_px, title_px, ro.width_px, ro.height_px, fg, scale);
  }
  int k = 0;
  for (std::size_t z = 0; z < present.size(); ++z) {
    if (!present[z]) continue;
    const int x = int(views.size()) * ro.width_px + (k / rows_per_column) * column_px + 4 * scale;
    const int y = title_px + 4 * scale + (k % rows_per_column) * row_px;
    figure.fill_rect(x, y, 8 * scale, kGlyphHeightPx * scale, zone_colour(z));
    draw_text(figure, x + 11 * scale, y, mesh.zone_names[z], fg, scale);
    ++k;
  }
  return encode_png(figure);
}

}  // namespace uvdose::render
