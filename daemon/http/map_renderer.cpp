// make_map_renderer: the profile's false-colour mannequin from the snapshot (its body mesh and
// per-vertex doses of today) through the engine's render module; the server caches per minute.
#include "daemon/http/map_renderer.hpp"

#include <spdlog/spdlog.h>

#include "engine/render/render.hpp"

namespace uvdose::http {
namespace {

const daemon::ProfileSnapshot* find(const daemon::Snapshot& s, const std::string& name) {
  for (const auto& p : s.profiles)
    if (p.name == name && p.mesh && p.vertex_total_jm2) return &p;
  return nullptr;
}

}  // namespace

MapRenderer make_map_renderer() {
  MapRenderer r;
  r.png = [](const daemon::Snapshot& s, const std::string& profile, const std::string& view,
              double scale_max_jm2) -> std::string {
    const auto* p = find(s, profile);
    if (!p) return {};
    render::DoseRenderOptions o;
    o.view = view;
    o.colour_map = render::ColourMap::viridis;
    o.scale_max_jm2 = scale_max_jm2;
    o.bare = true;
    o.bare_view_labels = true;  // "front", and "right"/"left" where the body's sides are: as the CLI's maps
    // 1:2, the frame the body is fitted into (90 % of its tighter axis) at one scale in x and y:
    // the page shows it at this aspect, so the body is never stretched.
    o.width_px = 240;
    o.height_px = 480;
    o.threads = 1;  // an HTTP worker must not take every core from the minute loop
    auto png = render::render_dose_png(*p->mesh, *p->vertex_total_jm2, o);
    if (!png) {
      spdlog::warn("map of {}: {}", profile, png.message());
      return {};
    }
    return std::move(*png);
  };
  r.ply = [](const daemon::Snapshot& s, const std::string& profile) -> std::string {
    const auto* p = find(s, profile);
    if (!p) return {};
    return render::dose_ply(*p->mesh, *p->vertex_total_jm2, render::ColourMap::viridis, p->map_scale_max_jm2);
  };
  return r;
}

}  // namespace uvdose::http
