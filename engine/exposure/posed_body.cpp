// PosedBody on Embree: the scene per bearing (one for all bearings unless world-fixed occluders
// exist), cached view factors, and the per-minute irradiance with the DESIGN.md section 4 shortcuts.
#include "engine/exposure/posed_body.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <map>
#include <mutex>
#include <numbers>

#include "engine/geometry/mesh_ops.hpp"
#include "engine/visibility/embree_scene.hpp"
#include "engine/visibility/occluders.hpp"
#include "engine/visibility/ray_origins.hpp"
#include "engine/visibility/supports.hpp"
#include "engine/visibility/view_factor_cache.hpp"
#include "engine/visibility/view_factors.hpp"

namespace uvdose::exposure {
namespace {

using geometry::Mesh;
using geometry::Vec3;

// Everything visibility needs at one bearing: the scene in the body frame and, once asked for, the view factors.
struct BearingState {
  std::vector<Mesh> world_occluders_in_body_frame;
  std::unique_ptr<visibility::RayScene> scene;
  std::optional<visibility::ViewFactors> vf;
};

class EmbreePosedBody final : public PosedBody {
 public:
  Mesh body;
  std::vector<Mesh> body_occluders, world_occluders;
  VisibilityOptions options;
  std::shared_ptr<visibility::EmbreeDevice> device;
  std::vector<geometry::Vec3f> origins;  // one ray origin per body vertex (visibility::ray_origins)
  std::vector<std::uint8_t> contact;     // per vertex: pressed against the ground or a support, unlit
  std::shared_ptr<BearingState> base;  // bearing 0

  // World occluders only: states by bearing, most recently used kept. Bounded, because a mode like
  // back_to_sun or random meets a new bearing nearly every minute: unbounded, each minute's scene and
  // view factors stayed in memory for good (uvdosed's RSS grew ~40 MiB per beach day with a parasol).
  static constexpr std::size_t kMaxBearingStates = 32;
  struct CachedState {
    std::shared_ptr<BearingState> state;
    std::uint64_t last_used = 0;
  };
  mutable std::mutex mutex;
  mutable std::map<long long, CachedState> by_bearing;
  mutable std::uint64_t uses = 0;

  const Mesh& mesh() const override { return body; }
  std::span<const float> f_sky() const override { return base->vf->f_sky; }
  std::span<const float> f_gnd() const override { return base->vf->f_gnd; }
  std::span<const float> sky_zenith_moment() const override { return base->vf->sky_zenith_moment; }
  std::span<const std::uint8_t> in_contact() const override { return contact; }

  // Skin in contact sees neither sky nor ground, whatever the rays found (they start just outside
  // a surface that the support or the ground presses flat).
  void apply_contact(visibility::ViewFactors& vf) const {
    for (std::size_t i = 0; i < contact.size(); ++i)
      if (contact[i]) vf.f_sky[i] = vf.f_gnd[i] = vf.sky_zenith_moment[i] = 0.0f;
  }

  Result<std::shared_ptr<BearingState>> make_state(double bearing_deg) const {
    auto st = std::make_shared<BearingState>();
    const geometry::Mat3 to_body = transpose(geometry::body_to_world(bearing_deg));
    for (const Mesh& w : world_occluders) {
      Mesh m = w;
      geometry::transform(m, to_body, {0, 0, 0});
      st->world_occluders_in_body_frame.push_back(std::move(m));
    }
    std::vector<const Mesh*> meshes{&body};
    for (const Mesh& m : body_occluders) meshes.push_back(&m);
    for (const Mesh& m : st->world_occluders_in_body_frame) meshes.push_back(&m);
    auto scene = visibility::RayScene::build(device, meshes);
    if (!scene) return scene.error();
    st->scene = std::move(*scene);
    return st;
  }

  // Computes (or loads) the view factors of `st`; the caller holds `mutex` or owns `st` alone.
  void ensure_view_factors(BearingState& st) const {
    if (st.vf) return;
    std::vector<const Mesh*> occ;
    for (const Mesh& m : body_occluders) occ.push_back(&m);
    for (const Mesh& m : st.world_occluders_in_body_frame) occ.push_back(&m);
    const visibility::SkySampling sampling{options.estimator, options.directions, options.target_error, options.view_factor_seed,
                                           options.ground_directions};
    const auto key = visibility::view_factor_key(body, occ, sampling);
    if (!options.cache_dir.empty()) {
      if (auto cached = visibility::load_cached_view_factors(options.cache_dir, key, body.vertex_count())) {
        st.vf = std::move(*cached);
        apply_contact(*st.vf);
        return;
      }
    }
    st.vf = visibility::compute_view_factors(st.scene->get(), body, sampling, origins, options.threads);
    if (!options.cache_dir.empty())
      if (auto s = visibility::store_cached_view_factors(options.cache_dir, key, *st.vf); !s)
        spdlog::warn("{}", s.message());
    apply_contact(*st.vf);
  }

  std::shared_ptr<BearingState> state_at(double bearing_deg, bool with_view_factors) const {
    if (world_occluders.empty()) return base;
    double b = std::fmod(bearing_deg, 360.0);
    if (b < 0) b += 360.0;
    const long long key = std::llround(b * 1e6);  // bearings equal to a micro-degree share a state
    if (key == 0 || key == 360000000LL) return base;
    std::lock_guard lock(mutex);
    auto it = by_bearing.find(key);
    if (it == by_bearing.end()) {
      if (by_bearing.size() >= kMaxBearingStates) {
        auto oldest = by_bearing.begin();
        for (auto j = by_bearing.begin(); j != by_bearing.end(); ++j)
          if (j->second.last_used < oldest->second.last_used) oldest = j;
        by_bearing.erase(oldest);  // callers still holding it keep their shared_ptr
      }
      auto st = make_state(b);
      if (!st) throw std::runtime_error(st.message());  // the same meshes built at bearing 0: not expected
      it = by_bearing.emplace(key, CachedState{std::move(*st), 0}).first;
    }
    it->second.last_used = ++uses;
    if (with_view_factors) ensure_view_factors(*it->second.state);
    return it->second.state;
  }

  using PosedBody::irradiance;
  void irradiance(const SunGeometry& sun, double bearing_deg, const sky::Components& c, const sky::DiffuseSky& sky,
                  const std::vector<std::uint8_t>* mask, VertexIrradiance& out) const override {
    const std::size_t n = body.vertex_count();
    out.resize(n);
    if (mask && mask->size() != n) throw std::invalid_argument("PosedBody::irradiance: vertex_mask size != vertex count");
    const bool all = !options.shortcuts;
    const bool sun_up = sun.zenith_deg < 90.0;
    const bool need_direct = all || ((c.direct_normal_wm2 > 0 || sky.circumsolar_normal_wm2 > 0) && sun_up);
    const bool need_diffuse = all || sky.isotropic_wm2 != 0 || sky.zenith_gradient_wm2 != 0;
    const bool need_reflected = all || c.reflected_wm2 != 0;  // no ground work when E_r = 0
    if (!need_direct && !need_diffuse && !need_reflected) return;
    if (!world_occluders.empty() && options.world_bearing_step_deg > 0)
      bearing_deg = options.world_bearing_step_deg * std::round(bearing_deg / options.world_bearing_step_deg);
    const auto st = state_at(bearing_deg, need_diffuse || need_reflected);
    auto active = [&](std::size_t i) { return !mask || (*mask)[i]; };

    if (need_diffuse || need_reflected) {
      const auto& vf = *st->vf;
      const bool gradient = sky.zenith_gradient_wm2 != 0;
      for (std::size_t i = 0; i < n; ++i) {
        if (!active(i)) continue;
        if (need_diffuse) {
          out.diffuse_wm2[i] = sky.isotropic_wm2 * vf.f_sky[i];
          if (gradient) out.diffuse_wm2[i] += sky.zenith_gradient_wm2 * vf.sky_zenith_moment[i];
        }
        if (need_reflected) out.reflected_wm2[i] = c.reflected_wm2 * vf.f_gnd[i];
      }
    }
    if (need_direct) {
      constexpr double kRad = std::numbers::pi / 180.0;
      const double z = sun.zenith_deg * kRad, a = sun.azimuth_deg * kRad;
      const Vec3 s_world{std::sin(z) * std::sin(a), std::sin(z) * std::cos(a), std::cos(z)};
      const Vec3 s = transpose(geometry::body_to_world(bearing_deg)) * s_world;
      thread_local std::vector<float> visible;  // reused across calls: no allocation per bearing
      visibility::direct_visibility(st->scene->get(), body, s, origins, options.threads, mask, !all, visible);
      // The aureole comes from the sun's direction: the beam's own factor max(0, n.s) V(s).
      const double circumsolar = sky.circumsolar_normal_wm2;
      for (std::size_t i = 0; i < n; ++i) {
        if (!active(i)) continue;
        const double factor = contact[i] ? 0.0 : std::max(0.0, dot(Vec3(body.normals[i]), s)) * visible[i];
        out.direct_wm2[i] = c.direct_normal_wm2 * factor;
        if (circumsolar != 0) out.diffuse_wm2[i] += circumsolar * factor;
      }
    }
  }
};

// The lowest world z of the body: below -kGroundToleranceM it is under the ground.
Status check_above_ground(const Mesh& m) {
  double lowest = 1e300;
  for (const auto& p : m.positions_m) lowest = std::min(lowest, m.frame_origin_m[2] + double(p[2]));
  if (lowest >= -kGroundToleranceM) return Ok{};
  return make_error(fmt::format(
      "PosedBody: the body reaches {:.4g} m below the ground plane z = 0, where every vertex would see only ground; "
      "stand it on the ground (uvdose viewfactors --on-ground, or MeshLoadOptions::place_on_ground)",
      -lowest));
}

Status check_body(const Mesh& m) {
  const std::size_t n = m.vertex_count();
  if (n == 0 || m.triangles.empty()) return make_error("PosedBody: the body mesh is empty");
  if (m.normals.size() != n || m.vertex_area_m2.size() != n || m.vertex_zone.size() != n)
    return make_error("PosedBody: the body mesh lacks normals, vertex areas or zones for some vertices");
  for (const auto& t : m.triangles)
    for (auto v : t)
      if (v >= n) return make_error("PosedBody: a triangle index is out of range");
  for (auto z : m.vertex_zone)
    if (z >= m.zone_names.size()) return make_error("PosedBody: a vertex zone index is out of range");
  return Ok{};
}

}  // namespace

Result<std::shared_ptr<const PosedBody>> PosedBody::build(geometry::Mesh body, std::vector<Occluder> occluders,
                                                          const VisibilityOptions& options) {
  if (auto s = check_body(body); !s) return s.error();
  if (!options.allow_below_ground)
    if (auto s = check_above_ground(body); !s) return s.error();
  if (options.directions < 1 || options.directions > (1 << 20))
    return make_error("visibility: directions " + std::to_string(options.directions) + " is outside [1, 1048576]");
  if (!(options.target_error >= 0 && options.target_error <= 1))
    return make_error("visibility: target error " + std::to_string(options.target_error) + " is outside [0, 1]");
  if (options.threads < 0) return make_error("visibility: threads must be >= 0");
  if (!(options.world_bearing_step_deg >= 0 && options.world_bearing_step_deg <= 90))
    return make_error("visibility: world_bearing_step_deg must be in [0, 90]");
  auto device = visibility::EmbreeDevice::create(options.threads);
  if (!device) return device.error();
  auto pb = std::make_shared<EmbreePosedBody>();
  pb->options = options;
  pb->device = *device;
  const visibility::HeadFrame head = visibility::find_head(body);
  std::vector<visibility::SupportBox> supports;
  for (std::size_t k = 0; k < occluders.size(); ++k) {
    if (visibility::is_support(occluders[k].kind)) {
      auto boxes = visibility::support_boxes(occluders[k].kind, body);
      if (!boxes) return make_error("support: " + boxes.message());
      pb->body_occluders.push_back(visibility::boxes_mesh(*boxes, body));
      supports.insert(supports.end(), boxes->begin(), boxes->end());
      continue;
    }
    auto m = visibility::occluder_mesh(occluders[k], head);
    // A hat is fitted in the body's local frame (find_head reads local positions): give it that frame.
    if (m && !visibility::is_world_fixed(occluders[k].kind)) m->frame_origin_m = body.frame_origin_m;
    if (!m) return make_error("occluder " + std::to_string(k) + " (" + std::string(visibility::to_string(occluders[k].kind)) + "): " + m.message());
    (visibility::is_world_fixed(occluders[k].kind) ? pb->world_occluders : pb->body_occluders).push_back(std::move(*m));
  }
  pb->origins = visibility::ray_origins(body);
  // A scene that declares its ground elsewhere (allow_below_ground) has no ground at z = 0 to press
  // on, and a mesh that is not a body (ground_contact false) has no soft tissue to press with.
  pb->contact = visibility::contact_vertices(body, supports, options.ground_contact && !options.allow_below_ground);
  pb->body = std::move(body);
  auto st = pb->make_state(0.0);
  if (!st) return st.error();
  pb->base = std::move(*st);
  pb->ensure_view_factors(*pb->base);
  return std::shared_ptr<const PosedBody>(std::move(pb));
}

}  // namespace uvdose::exposure
