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

// The map's scale: the day's hottest vertex, but at least the skin type's MED so that a
// morning's small doses do not look alarming.
double scale_of(const daemon::ProfileSnapshot& p) {
  return std::max(render::default_scale_max(*p.vertex_total_jm2), p.med_jm2);
}

}  // namespace

MapRenderer make_map_renderer() {
  MapRenderer r;
  r.png = [](const daemon::Snapshot& s, const std::string& profile, const std::string& view) -> std::string {
    const auto* p = find(s, profile);
    if (!p) return {};
    render::DoseRenderOptions o;
    o.view = view;
    o.colour_map = render::ColourMap::viridis;
    o.scale_max_jm2 = scale_of(*p);
    o.title = p->name + " " + p->local_day + " (" + view + ")";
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
    return render::dose_ply(*p->mesh, *p->vertex_total_jm2, render::ColourMap::viridis, scale_of(*p));
  };
  return r;
}

}  // namespace uvdose::http
