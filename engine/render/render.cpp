// Orthographic Embree renders of per-vertex colours, figure composition (title, view names, colour
// bar) and the dose PNG / PLY entry points of render.hpp.
#include "engine/render/render.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "common/parallel.hpp"
#include "engine/geometry/mesh_io.hpp"
#include "engine/geometry/mesh_ops.hpp"
#include "engine/render/bitmap_font.hpp"
#include "engine/visibility/embree_scene.hpp"

namespace uvdose::render {

using geometry::Vec3;

namespace {

constexpr std::array<View, 5> kAllViews = {View::front, View::back, View::left, View::right, View::top};
constexpr double kFill = 0.9;  // the body spans 90 % of the tighter image axis

// Extent of an axis-aligned box of size `extent` along a (signed, axis-aligned or not) unit axis.
double extent_along(Vec3 axis, Vec3 extent) {
  return std::abs(axis.x) * extent.x + std::abs(axis.y) * extent.y + std::abs(axis.z) * extent.z;
}

}  // namespace

Result<View> parse_view(const std::string& name) {
  for (View v : kAllViews)
    if (name == to_string(v)) return v;
  return make_error("unknown view '" + name + "' (front, back, left, right, top or front_back)");
}

std::string_view to_string(View view) {
  switch (view) {
    case View::front: return "front";
    case View::back: return "back";
    case View::left: return "left";
    case View::right: return "right";
    case View::top: return "top";
  }
  return "front";
}

std::span<const View> all_views() { return kAllViews; }

Result<std::vector<View>> parse_view_set(const std::string& name) {
  if (name == "front_back") return std::vector<View>{View::front, View::back};
  auto v = parse_view(name);
  if (!v) return v.error();
  return std::vector<View>{*v};
}

ViewFrame view_frame(View view) {
  // right = direction x up, so every image is seen as a camera looking along `direction` sees it.
  switch (view) {
    case View::front: return {{0, -1, 0}, {-1, 0, 0}, {0, 0, 1}};
    case View::back: return {{0, 1, 0}, {1, 0, 0}, {0, 0, 1}};
    case View::left: return {{1, 0, 0}, {0, -1, 0}, {0, 0, 1}};
    case View::right: return {{-1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    case View::top: return {{0, 0, -1}, {1, 0, 0}, {0, 1, 0}};
  }
  return {{0, -1, 0}, {-1, 0, 0}, {0, 0, 1}};
}

void draw_view_labels(Image& image, View view, int x, int y, int width_px, int height_px, Rgb8 colour, int scale) {
  const bool side = view == View::left || view == View::right;
  draw_text(image, x + 4 * scale, y + 4 * scale, std::string(to_string(view)) + (side ? " side" : ""), colour, scale);
  if (side) return;
  // The image's right axis in body coordinates: the body's right is +x (geometry/body_zones.cpp).
  const bool body_right_on_image_right = view_frame(view).right.x > 0;
  const std::string on_left = body_right_on_image_right ? "left" : "right";
  const std::string on_right = body_right_on_image_right ? "right" : "left";
  const int text_y = y + height_px - text_height_px(scale) - 4 * scale;
  draw_text(image, x + 4 * scale, text_y, on_left, colour, scale);
  draw_text(image, x + width_px - 4 * scale - text_width_px(on_right, scale), text_y, on_right, colour, scale);
}

Rgb8 background_colour(bool dark) { return dark ? Rgb8{24, 24, 28} : Rgb8{255, 255, 255}; }
Rgb8 foreground_colour(bool dark) { return dark ? Rgb8{235, 235, 235} : Rgb8{0, 0, 0}; }

BodyRenderer::BodyRenderer() = default;
BodyRenderer::BodyRenderer(BodyRenderer&&) noexcept = default;
BodyRenderer& BodyRenderer::operator=(BodyRenderer&&) noexcept = default;
BodyRenderer::~BodyRenderer() = default;

Result<BodyRenderer> BodyRenderer::create(const geometry::Mesh& mesh, int threads) {
  if (mesh.triangles.empty()) return make_error("render: the mesh has no triangles");
  if (mesh.normals.size() != mesh.vertex_count()) return make_error("render: the mesh has no vertex normals");
  BodyRenderer r;
  r.mesh_ = mesh;
  const geometry::Bounds b = geometry::bounds_of(mesh);
  r.centre_m_ = (b.lo + b.hi) * 0.5;
  r.extent_m_ = b.hi - b.lo;
  auto device = visibility::EmbreeDevice::create(threads);
  if (!device) return device.error();
  r.device_ = std::move(device.value());
  const geometry::Mesh* meshes[] = {&r.mesh_};
  auto scene = visibility::RayScene::build(r.device_, meshes);
  if (!scene) return scene.error();
  r.scene_ = std::move(scene.value());
  return r;
}

double BodyRenderer::fit_metres_per_pixel(std::span<const View> views, int width_px, int height_px) const {
  double mpp = 0;
  for (View v : views) {
    const ViewFrame f = view_frame(v);
    mpp = std::max(mpp, extent_along(f.right, extent_m_) / (kFill * std::max(1, width_px)));
    mpp = std::max(mpp, extent_along(f.up, extent_m_) / (kFill * std::max(1, height_px)));
  }
  return mpp > 0 ? mpp : 1e-3;
}

ViewHits BodyRenderer::trace(View view, const BodyRenderOptions& options, double metres_per_pixel) const {
  ViewHits hits;
  hits.view = view;
  hits.width_px = std::max(1, options.width_px);
  hits.height_px = std::max(1, options.height_px);
  hits.samples_per_axis = options.supersample ? 2 : 1;
  const int spa = hits.samples_per_axis;
  const int sw = hits.width_px * spa, sh = hits.height_px * spa;
  hits.samples.assign(std::size_t(sw) * sh, {});
  const ViewFrame f = view_frame(view);
  // Rays start behind the whole body (outside its bounding box) and run through it.
  const double back_off_m = geometry::length(extent_m_) + 1.0;
  const double ambient = std::clamp(options.ambient, 0.0, 1.0);
  RTCScene scene = scene_->get();
  const auto& normals = mesh_.normals;
  const auto& tris = mesh_.triangles;
  parallel_for(std::size_t(sh), options.threads, 8, [&](std::size_t row_begin, std::size_t row_end) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    for (std::size_t row = row_begin; row < row_end; ++row) {
      const double screen_v = (hits.height_px / 2.0 - (double(row) + 0.5) / spa) * metres_per_pixel;
      for (int col = 0; col < sw; ++col) {
        const double screen_u = ((col + 0.5) / spa - hits.width_px / 2.0) * metres_per_pixel;
        const Vec3 origin = centre_m_ + f.right * screen_u + f.up * screen_v - f.direction * back_off_m;
        RTCRayHit rh{};
        rh.ray.org_x = float(origin.x), rh.ray.org_y = float(origin.y), rh.ray.org_z = float(origin.z);
        rh.ray.dir_x = float(f.direction.x), rh.ray.dir_y = float(f.direction.y), rh.ray.dir_z = float(f.direction.z);
        rh.ray.tnear = 0;
        rh.ray.tfar = std::numeric_limits<float>::infinity();
        rh.ray.mask = 0xFFFFFFFFu;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(scene, &context, &rh);
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
        ViewHits::Sample& s = hits.samples[row * sw + std::size_t(col)];
        s.triangle = rh.hit.primID;
        s.u = rh.hit.u, s.v = rh.hit.v;
        const auto& t = tris[rh.hit.primID];
        const double w0 = 1.0 - s.u - s.v;
        Vec3 n = Vec3(normals[t[0]]) * w0 + Vec3(normals[t[1]]) * double(s.u) + Vec3(normals[t[2]]) * double(s.v);
        if (geometry::length(n) < 1e-6) n = Vec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
        // |n.d|: two-sided, so surfaces seen from inside (open meshes) are lit too.
        const double lambert = std::abs(geometry::dot(geometry::normalize(n), f.direction));
        s.shade = float(ambient + (1.0 - ambient) * lambert);
      }
    }
  });
  return hits;
}

Image BodyRenderer::shade(const ViewHits& hits, std::span<const Rgb8> vertex_rgb, bool dark_background) const {
  if (vertex_rgb.size() != mesh_.vertex_count())
    throw std::invalid_argument("render: " + std::to_string(vertex_rgb.size()) + " colours for " +
                                std::to_string(mesh_.vertex_count()) + " vertices");
  const Rgb8 bg = background_colour(dark_background);
  Image image(hits.width_px, hits.height_px, bg);
  const int spa = hits.samples_per_axis;
  const std::size_t sw = std::size_t(hits.width_px) * spa;
  const double per_sample = 1.0 / (spa * spa);
  for (int y = 0; y < hits.height_px; ++y)
    for (int x = 0; x < hits.width_px; ++x) {
      double acc[3] = {0, 0, 0};
      for (int j = 0; j < spa; ++j)
        for (int i = 0; i < spa; ++i) {
          const ViewHits::Sample& s = hits.samples[(std::size_t(y) * spa + j) * sw + std::size_t(x) * spa + i];
          if (s.triangle == ViewHits::kMiss) {
            for (int c = 0; c < 3; ++c) acc[c] += bg[c];
            continue;
          }
          const auto& t = mesh_.triangles[s.triangle];
          const double w[3] = {1.0 - s.u - s.v, s.u, s.v};
          for (int c = 0; c < 3; ++c) {
            const double base = w[0] * vertex_rgb[t[0]][c] + w[1] * vertex_rgb[t[1]][c] + w[2] * vertex_rgb[t[2]][c];
            acc[c] += base * s.shade;
          }
        }
      Rgb8 out;
      for (int c = 0; c < 3; ++c) out[c] = std::uint8_t(std::clamp(std::lround(acc[c] * per_sample), 0L, 255L));
      image.set(x, y, out);
    }
  return image;
}

Image BodyRenderer::render(View view, std::span<const Rgb8> vertex_rgb, const BodyRenderOptions& options,
                           double metres_per_pixel) const {
  return shade(trace(view, options, metres_per_pixel), vertex_rgb, options.dark_background);
}

FigureLayout figure_layout(int view_count, int view_width_px, int view_height_px) {
  FigureLayout l;
  const int s = std::max(1, view_height_px / 400);
  l.text_scale = s;
  l.view_count = std::max(1, view_count);
  l.view_width_px = std::max(1, view_width_px);
  l.view_height_px = std::max(1, view_height_px);
  l.title_height_px = (kGlyphHeightPx + 10) * s;
  // Panel: margin, bar, tick, gap, labels of up to 7 characters, margin.
  l.bar_panel_width_px = (6 + 10 + 3 + 2 + 7 * kGlyphAdvancePx + 6) * s;
  l.bar_x_px = l.view_count * l.view_width_px + 6 * s;
  l.bar_width_px = 10 * s;
  l.bar_top_px = l.title_height_px + (6 + kGlyphHeightPx + 6) * s;  // below the units
  l.bar_bottom_px = std::max(l.bar_top_px + 1, l.title_height_px + l.view_height_px - 10 * s);
  l.width_px = l.view_count * l.view_width_px + l.bar_panel_width_px;
  l.height_px = l.title_height_px + l.view_height_px;
  return l;
}

Image compose_figure(std::span<const Image> views, std::span<const View> names, const FigureText& text) {
  const int w = views.empty() ? 1 : views.front().width_px, h = views.empty() ? 1 : views.front().height_px;
  const FigureLayout l = figure_layout(int(views.size()), w, h);
  const Rgb8 fg = foreground_colour(text.dark_background);
  Image fig(l.width_px, l.height_px, background_colour(text.dark_background));
  const int s = l.text_scale;
  for (std::size_t i = 0; i < views.size(); ++i) {
    fig.blit(views[i], l.view_x_px(int(i)), l.title_height_px);
    if (i < names.size()) draw_view_labels(fig, names[i], l.view_x_px(int(i)), l.title_height_px, w, h, fg, s);
  }
  // Title: centred over the figure, at a smaller scale when it would not fit.
  int ts = s;
  while (ts > 1 && text_width_px(text.title, ts) > l.width_px - 8) --ts;
  const int title_x = std::max(4, (l.width_px - text_width_px(text.title, ts)) / 2);
  draw_text(fig, title_x, (l.title_height_px - text_height_px(ts)) / 2, text.title, fg, ts);
  // Colour bar: each row shows the colour of the value at its height, 0 at the bottom.
  const int span_px = l.bar_bottom_px - l.bar_top_px;
  const double top = text.scale_max > 0 ? text.scale_max : 1.0;
  for (int y = l.bar_top_px; y <= l.bar_bottom_px; ++y) {
    const double value = top * double(l.bar_bottom_px - y) / span_px;
    fig.fill_rect(l.bar_x_px, y, l.bar_width_px, 1, colour_of(text.map, value, top));
  }
  fig.fill_rect(l.bar_x_px - 1, l.bar_top_px - 1, l.bar_width_px + 2, 1, fg);
  fig.fill_rect(l.bar_x_px - 1, l.bar_bottom_px + 1, l.bar_width_px + 2, 1, fg);
  fig.fill_rect(l.bar_x_px - 1, l.bar_top_px - 1, 1, span_px + 3, fg);
  fig.fill_rect(l.bar_x_px + l.bar_width_px, l.bar_top_px - 1, 1, span_px + 3, fg);
  for (const LegendTick& t : legend_ticks(text.map, top)) {
    const int y = l.bar_bottom_px - int(std::lround(t.value / top * span_px));
    const int tick_x = l.bar_x_px + l.bar_width_px;
    fig.fill_rect(tick_x, y - (s > 1 ? 1 : 0), 3 * s, s > 1 ? 2 : 1, fg);
    draw_text(fig, tick_x + 5 * s, y - text_height_px(s) / 2, t.label, fg, s);
  }
  draw_text(fig, l.bar_x_px, l.title_height_px + 6 * s, text.units, fg, s);
  return fig;
}

Result<std::string> render_dose_png(const geometry::Mesh& mesh, std::span<const double> vertex_dose_jm2,
                                    const DoseRenderOptions& options) {
  if (vertex_dose_jm2.size() != mesh.vertex_count())
    return make_error("render: " + std::to_string(vertex_dose_jm2.size()) + " doses for " +
                      std::to_string(mesh.vertex_count()) + " vertices");
  auto views = parse_view_set(options.view);
  if (!views) return views.error();
  constexpr int kMinPx = 32, kMaxPx = 8192;
  if (options.width_px < kMinPx || options.width_px > kMaxPx || options.height_px < kMinPx || options.height_px > kMaxPx)
    return make_error("render: view size " + std::to_string(options.width_px) + "x" + std::to_string(options.height_px) +
                      " outside " + std::to_string(kMinPx) + ".." + std::to_string(kMaxPx) + " pixels");
  if (!std::isfinite(options.scale_max_jm2)) return make_error("render: the scale maximum is not finite");
  const double scale = options.scale_max_jm2 > 0 ? options.scale_max_jm2 : default_scale_max(vertex_dose_jm2);
  auto renderer = BodyRenderer::create(mesh, options.threads);
  if (!renderer) return renderer.error();
  const std::vector<Rgb8> colours = vertex_colours(vertex_dose_jm2, options.colour_map, scale);
  const BodyRenderOptions body{.width_px = options.width_px, .height_px = options.height_px,
                               .supersample = options.supersample, .dark_background = options.dark_background,
                               .threads = options.threads};
  const double mpp = renderer->fit_metres_per_pixel(*views, body.width_px, body.height_px);
  std::vector<Image> images;
  for (View v : *views) images.push_back(renderer->render(v, colours, body, mpp));
  if (options.bare) {
    Image row(body.width_px * static_cast<int>(images.size()), body.height_px, background_colour(options.dark_background));
    const int text_scale = figure_layout(static_cast<int>(images.size()), body.width_px, body.height_px).text_scale;
    for (std::size_t i = 0; i < images.size(); ++i) {
      row.blit(images[i], body.width_px * static_cast<int>(i), 0);
      if (options.bare_view_labels)
        draw_view_labels(row, (*views)[i], body.width_px * static_cast<int>(i), 0, body.width_px, body.height_px,
                         foreground_colour(options.dark_background), text_scale);
    }
    return encode_png(row);
  }
  const FigureText text{.title = options.title, .units = options.units, .map = options.colour_map,
                        .scale_max = scale, .dark_background = options.dark_background};
  return encode_png(compose_figure(images, *views, text));
}

namespace {

geometry::PlyWriteOptions dose_ply_options(const geometry::Mesh& mesh, std::span<const double> dose,
                                           const std::vector<Rgb8>& colours) {
  if (dose.size() != mesh.vertex_count())
    throw std::invalid_argument("dose_ply: " + std::to_string(dose.size()) + " doses for " +
                                std::to_string(mesh.vertex_count()) + " vertices");
  return {.vertex_rgb = colours, .vertex_quality = dose, .binary = true};
}

}  // namespace

std::string dose_ply(const geometry::Mesh& mesh, std::span<const double> vertex_dose_jm2, ColourMap map,
                     double scale_max_jm2) {
  const double scale = scale_max_jm2 > 0 ? scale_max_jm2 : default_scale_max(vertex_dose_jm2);
  const std::vector<Rgb8> colours = vertex_colours(vertex_dose_jm2, map, scale);
  const auto options = dose_ply_options(mesh, vertex_dose_jm2, colours);
  std::ostringstream out(std::ios::binary);
  if (auto s = geometry::write_ply(mesh, out, options); !s) throw std::runtime_error(s.message());
  return std::move(out).str();
}

Status write_dose_ply(const geometry::Mesh& mesh, std::span<const double> vertex_dose_jm2, ColourMap map,
                      double scale_max_jm2, const std::string& path) {
  if (vertex_dose_jm2.size() != mesh.vertex_count())
    return make_error(path + ": " + std::to_string(vertex_dose_jm2.size()) + " doses for " +
                      std::to_string(mesh.vertex_count()) + " vertices");
  const double scale = scale_max_jm2 > 0 ? scale_max_jm2 : default_scale_max(vertex_dose_jm2);
  const std::vector<Rgb8> colours = vertex_colours(vertex_dose_jm2, map, scale);
  return geometry::write_ply(mesh, path, dose_ply_options(mesh, vertex_dose_jm2, colours));
}

}  // namespace uvdose::render
