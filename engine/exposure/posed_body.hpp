// A posed body ready for exposure: its mesh, the Embree scene (body, ground plane, occluders),
// the per-vertex sky and ground view factors, and the per-minute irradiance of each vertex.
// This header is the contract between the geometry side (meshes, mannequin, Embree, view factors)
// and the dose side (profiles, accumulation, `uvdose expose`, the daemon).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "common/result.hpp"
#include "engine/dose/vertex_irradiance.hpp"
#include "engine/geometry/mesh.hpp"
#include "engine/sky/components.hpp"
#include "engine/sky/sky_model.hpp"
#include "engine/visibility/occluder.hpp"
#include "engine/visibility/sky_sampling.hpp"

namespace uvdose::exposure {

// Frames: world x east, y north, z up. A body faces +y at bearing 0; at bearing b (degrees
// clockwise from north) it is turned about the vertical axis through its origin so that it faces b.
struct SunGeometry {
  double zenith_deg = 0;   // refracted topocentric zenith from SPA
  double azimuth_deg = 0;  // from north, eastward
};

struct VisibilityOptions {
  // Cosine-weighted directions per vertex for F_sky and F_gnd: with the fixed estimator (the
  // default) what each vertex gets, with the adaptive one the most a vertex gets
  // (visibility/sky_sampling.hpp). Fixed by default: on the MakeHuman body the adaptive estimator
  // is no better at equal rays and worse at the worst vertex (docs/performance.md, issue 28).
  int directions = 256;
  visibility::Estimator estimator = visibility::Estimator::fixed;
  double target_error = 0.0;   // adaptive: per-vertex target of the F_sky and F_gnd error; 0: derived from directions
  // visibility::SkySampling::scramble_seed: 0 the directions as always; another value one more
  // independent draw of them (the uncertainty Monte Carlo's re-seeded bodies).
  std::uint64_t view_factor_seed = 0;
  // visibility::SkySampling::ground_directions: 0 (or >= directions) all of them; the callers that
  // know the scene's albedo take visibility::ground_directions_for(directions, albedo).
  int ground_directions = 0;
  int threads = 0;             // 0: all hardware threads; 1 must work
  std::string cache_dir;       // empty: no on-disk cache of view factors
  // With world-fixed occluders (parasol, wall, mesh) the body's bearing is rounded to this step:
  // every bearing met costs a scene and a set of view factors (in memory and in the disk cache),
  // so a sun-following or random orientation would otherwise build new ones every minute.
  // 0: exact bearings. Without world-fixed occluders bearings are always exact (nothing is built).
  double world_bearing_step_deg = 1.0;
  // false: skip no work (direct rays for every vertex, day or night; every product computed). Tests and
  // benchmarks compare both settings: the results must be identical.
  bool shortcuts = true;
  // A body may not reach below the ground plane z = 0 (by more than kGroundToleranceM): its lower
  // part would silently see only ground (a mesh centred on its own origin, as MakeHuman exports).
  // true: a scene that declares its ground elsewhere (a pit, terrain) may cross it.
  bool allow_below_ground = false;
  // Skin within visibility::kContactDepthM of the ground and facing it counts as pressed on it
  // (soft tissue flattens under body weight): no light. Right for a body, wrong for any other mesh
  // (a cube, a body file read with the wrong --units): `uvdose viewfactors --mesh` turns it off
  // unless given --contact. Supports (chair, bench) always press, as they are fitted to a body.
  bool ground_contact = true;
};

// How far a body may dip under z = 0 and still count as standing on it (float rounding, a sole).
inline constexpr double kGroundToleranceM = 1e-3;

using dose::VertexIrradiance;
using visibility::Occluder;

class PosedBody {
 public:
  // Builds the scene and computes (or loads from the cache) F_sky and F_gnd for every vertex.
  static Result<std::shared_ptr<const PosedBody>> build(geometry::Mesh body, std::vector<Occluder> occluders,
                                                        const VisibilityOptions& options);
  virtual ~PosedBody() = default;

  virtual const geometry::Mesh& mesh() const = 0;
  // View factors at bearing 0 (equal at every bearing unless world-fixed occluders exist).
  virtual std::span<const float> f_sky() const = 0;
  virtual std::span<const float> f_gnd() const = 0;
  // The sky's zenith moment M per vertex at bearing 0 (visibility::ViewFactors), bearing-invariant as F_sky.
  virtual std::span<const float> sky_zenith_moment() const = 0;
  // Per vertex, 1 where the skin is pressed against the ground or a support (chair, bench): it gets
  // no light of any kind (F_sky = F_gnd = 0 above, no direct beam).
  virtual std::span<const std::uint8_t> in_contact() const = 0;

  // Writes into `out` (resized to the vertex count) E_b max(0, n.s) V(s), the diffuse sky's
  // D_iso F_sky + D_grad M + D_cs max(0, n.s) V(s) (`diffuse`, sky::diffuse_sky) and E_r F_gnd for
  // every vertex whose `vertex_mask` entry is non-zero (all vertices when null); other vertices get 0.
  // Casts direct rays only where E_b > 0 or D_cs > 0, the sun is up and n.s > 0.
  // `components.diffuse_wm2` is not read: `diffuse` carries the sky.
  virtual void irradiance(const SunGeometry& sun, double bearing_deg, const sky::Components& components,
                          const sky::DiffuseSky& diffuse, const std::vector<std::uint8_t>* vertex_mask,
                          VertexIrradiance& out) const = 0;
  // The isotropic sky: E_d F_sky.
  void irradiance(const SunGeometry& sun, double bearing_deg, const sky::Components& components,
                  const std::vector<std::uint8_t>* vertex_mask, VertexIrradiance& out) const {
    irradiance(sun, bearing_deg, components, sky::DiffuseSky::isotropic(components.diffuse_wm2), vertex_mask, out);
  }
};

}  // namespace uvdose::exposure
