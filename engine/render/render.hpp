// Pictures of per-vertex values (doses) on a body: orthographic Embree renders from front, back,
// left, right and top with a headlight, framed with a title and a colour bar, as PNG bytes or files;
// and PLY files with vertex colours (MeshLab). The daemon's HTTP API uses render_dose_png and dose_ply.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/result.hpp"
#include "engine/geometry/mesh.hpp"
#include "engine/geometry/vec3.hpp"
#include "engine/render/colormap.hpp"
#include "engine/render/image.hpp"

namespace uvdose::visibility {
class EmbreeDevice;
class RayScene;
}  // namespace uvdose::visibility

namespace uvdose::render {

// The body faces +y with z up. front: seen from +y looking towards -y (the body's right hand on
// the image's left, as in a photograph); back: from -y; left: the body's left side, from -x;
// right: from +x; top: from above, the body's front (+y) at the top of the image.
enum class View { front, back, left, right, top };

Result<View> parse_view(const std::string& name);
std::string_view to_string(View view);
std::span<const View> all_views();
// "front", ..., "top", or "front_back" (front and back side by side).
Result<std::vector<View>> parse_view_set(const std::string& name);

// Orthographic camera axes of a view in the mesh frame: rays travel along `direction`.
struct ViewFrame {
  geometry::Vec3 direction, right, up;
};
ViewFrame view_frame(View view);

struct BodyRenderOptions {
  int width_px = 400;          // one view
  int height_px = 800;
  bool supersample = true;     // 2 x 2 rays per pixel, box-filtered (smooth silhouettes)
  bool dark_background = false;
  double ambient = 0.3;        // shade = ambient + (1 - ambient) |n . d|: the headlight lets the shape read
  int threads = 0;             // 0: all hardware threads
};

Rgb8 background_colour(bool dark);
Rgb8 foreground_colour(bool dark);  // text, ticks and frames

// A view's caption and its sides, drawn on a view of `width_px` x `height_px` at (x, y): the
// caption top-left ("front", "left side": the body seen from its left), and on views that show
// both sides of the body the words "right" and "left" at the bottom corners where the body's
// right and left are (a front view has the body's right on the image's left), so that zones
// such as cheek_left and cheek_right are told apart on a map without zone names.
void draw_view_labels(Image& image, View view, int x, int y, int width_px, int height_px, Rgb8 colour, int scale);

// The primary-ray hits of one view, kept so that several colourings (colour maps) share one trace.
struct ViewHits {
  View view = View::front;
  int width_px = 0, height_px = 0, samples_per_axis = 1;
  struct Sample {
    std::uint32_t triangle = kMiss;
    float u = 0, v = 0;  // Embree's barycentrics: p = (1 - u - v) p0 + u p1 + v p2
    float shade = 0;     // Lambert factor of the headlight, ambient included
  };
  static constexpr std::uint32_t kMiss = 0xFFFFFFFFu;
  std::vector<Sample> samples;  // row-major over (width x spa) by (height x spa)
};

// An Embree scene of one mesh (kept by value) that renders any view with any per-vertex colours.
class BodyRenderer {
 public:
  static Result<BodyRenderer> create(const geometry::Mesh& mesh, int threads = 0);
  BodyRenderer(BodyRenderer&&) noexcept;
  BodyRenderer& operator=(BodyRenderer&&) noexcept;
  ~BodyRenderer();

  const geometry::Mesh& mesh() const { return mesh_; }
  // One pixel size (metres) for a set of views, so that the body fills 90 % of the tighter axis
  // of the most demanding view and every view of a figure has the same scale.
  double fit_metres_per_pixel(std::span<const View> views, int width_px, int height_px) const;
  ViewHits trace(View view, const BodyRenderOptions& options, double metres_per_pixel) const;
  // Colours the hits: vertex colours interpolated at each hit, times its shade; misses get the background.
  Image shade(const ViewHits& hits, std::span<const Rgb8> vertex_rgb, bool dark_background) const;
  Image render(View view, std::span<const Rgb8> vertex_rgb, const BodyRenderOptions& options,
               double metres_per_pixel) const;

 private:
  BodyRenderer();
  geometry::Mesh mesh_;
  geometry::Vec3 centre_m_, extent_m_;  // bounding box centre and size
  std::shared_ptr<visibility::EmbreeDevice> device_;
  std::unique_ptr<visibility::RayScene> scene_;
};

// What a figure shows around its view images.
struct FigureText {
  std::string title;            // top band, e.g. "gardener: 2024-06-21"
  std::string units = "J/m\u00b2";  // above the colour bar
  ColourMap map = ColourMap::viridis;
  double scale_max = 1;         // top of the colour bar, in `units`
  bool dark_background = false;
};

// Pixel layout of a figure: a title band on top, the views side by side, the colour bar panel at right.
struct FigureLayout {
  int text_scale = 1;           // bitmap font scale (glyphs are 5x7 x scale)
  int title_height_px = 0;
  int view_width_px = 0, view_height_px = 0, view_count = 0;
  int bar_panel_width_px = 0;
  int bar_x_px = 0, bar_width_px = 0, bar_top_px = 0, bar_bottom_px = 0;  // the gradient, inclusive rows
  int width_px = 0, height_px = 0;
  int view_x_px(int i) const { return i * view_width_px; }
};
FigureLayout figure_layout(int view_count, int view_width_px, int view_height_px);

// Frames rendered views (all of one size) with the title, view names and a colour bar with ticks.
Image compose_figure(std::span<const Image> views, std::span<const View> names, const FigureText& text);

struct DoseRenderOptions {
  std::string view = "front";       // front, back, left, right, top or front_back
  ColourMap colour_map = ColourMap::viridis;
  double scale_max_jm2 = 0;         // top of the scale; <= 0: the largest dose (1 when there is none)
  std::string title;
  std::string units = "J/m\u00b2";
  int width_px = 400;               // per view
  int height_px = 800;
  bool dark_background = false;
  bool supersample = true;
  int threads = 0;
  // The views alone, side by side: no title, view names or colour bar (a page that draws its own
  // scale, readable at any size, around a picture of the body's true aspect).
  bool bare = false;
  // With `bare`: each view still says what it is and where the body's sides are
  // (draw_view_labels, as on the figures), so that left and right zones are told apart.
  bool bare_view_labels = false;
};

// A PNG (bytes) of the doses on the mesh: one view (or front and back), title, colour bar, units.
// Errors: a dose count that differs from the vertex count, an unknown view, a bad size or scale.
Result<std::string> render_dose_png(const geometry::Mesh& mesh, std::span<const double> vertex_dose_jm2,
                                    const DoseRenderOptions& options);

// Binary PLY of the mesh with the doses as vertex colours (and as MeshLab's per-vertex "quality",
// J/m2) and zones. scale_max_jm2 <= 0: the largest dose. Throws std::invalid_argument when the
// dose count is not the vertex count (a caller's bug, not an input error).
std::string dose_ply(const geometry::Mesh& mesh, std::span<const double> vertex_dose_jm2, ColourMap map,
                     double scale_max_jm2);
// The same, written to `path` through geometry::write_ply.
Status write_dose_ply(const geometry::Mesh& mesh, std::span<const double> vertex_dose_jm2, ColourMap map,
                      double scale_max_jm2, const std::string& path);

}  // namespace uvdose::render
