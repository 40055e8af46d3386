// Render benchmarks: one 400x800 view of the standing mannequin (about 20k vertices) with Embree
// primary rays, with and without 2x2 supersampling, on 1 and 2 threads; PNG encoding; and the
// daemon's whole render_dose_png call (scene build, trace, figure, PNG). Prints a markdown table.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <limits>
#include <vector>

#include "engine/geometry/mannequin.hpp"
#include "engine/render/render.hpp"

namespace {

using namespace uvdose;
using Clock = std::chrono::steady_clock;

template <class F>
double best_ms(int repeats, F&& f) {
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = Clock::now();
    f();
    best = std::min(best, std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  return best;
}

}  // namespace

int main() {
  auto body = geometry::make_mannequin({.posture = geometry::Posture::standing, .target_vertices = 20000});
  if (!body) {
    std::fprintf(stderr, "%s\n", body.message().c_str());
    return 1;
  }
  std::vector<double> dose;
  for (const auto& p : body->positions_m) dose.push_back(p[2]);
  const auto colours = render::vertex_colours(dose, render::ColourMap::viridis, render::default_scale_max(dose));
  std::printf("Mesh: standing mannequin, %zu vertices, %zu triangles. View 400x800, front.\n\n", body->vertex_count(),
              body->triangles.size());
  std::printf("| what | threads | rays | time (ms, best of 10) | rays/s |\n|---|---:|---:|---:|---:|\n");
  for (int threads : {1, 2}) {
    auto r = render::BodyRenderer::create(*body, threads);
    if (!r) {
      std::fprintf(stderr, "%s\n", r.message().c_str());
      return 1;
    }
    const render::View front[] = {render::View::front};
    const double mpp = r->fit_metres_per_pixel(front, 400, 800);
    for (bool ss : {false, true}) {
      const render::BodyRenderOptions o{.width_px = 400, .height_px = 800, .supersample = ss, .threads = threads};
      const double rays = 400.0 * 800 * (ss ? 4 : 1);
      const double trace = best_ms(10, [&] { (void)r->trace(render::View::front, o, mpp); });
      const auto hits = r->trace(render::View::front, o, mpp);
      const double shade = best_ms(10, [&] { (void)r->shade(hits, colours, false); });
      std::printf("| trace (primary rays, %s) | %d | %.0f | %.1f | %.2e |\n", ss ? "2x2 supersampled" : "1 per pixel",
                  threads, rays, trace, rays / (trace / 1000));
      std::printf("| shade (colours, headlight, %s) | 1 | - | %.1f | - |\n", ss ? "2x2 box filter" : "1 per pixel", shade);
      if (threads == 2 && ss) {
        const auto image = r->shade(hits, colours, false);
        const double png = best_ms(10, [&] { (void)render::encode_png(image); });
        std::printf("| PNG encode of the 400x800 view | 1 | - | %.1f | - |\n", png);
      }
    }
  }
  render::DoseRenderOptions o;
  o.threads = 2;
  const double whole = best_ms(5, [&] { (void)render::render_dose_png(*body, dose, o); });
  o.view = "front_back";
  const double pair = best_ms(5, [&] { (void)render::render_dose_png(*body, dose, o); });
  std::printf("| render_dose_png front (scene build, trace 2x2, figure, PNG) | 2 | - | %.1f | - |\n", whole);
  std::printf("| render_dose_png front_back | 2 | - | %.1f | - |\n", pair);
  return 0;
}
