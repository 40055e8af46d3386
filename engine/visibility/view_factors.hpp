// Per-vertex sky and ground view factors and direct-sun visibility by ray casting (DESIGN.md
// sections 3-4). The ground is the plane z = 0: rays are clipped at it analytically, so a ray that
// reaches it unblocked (or leaves downwards) sees ground, one that leaves upwards sees sky.
// The ground is z = 0 in the world: at -frame_origin_m.z in the frame of a recentred mesh.
#pragma once

#include <embree3/rtcore.h>

#include <cstdint>
#include <span>
#include <vector>

#include "engine/geometry/mesh.hpp"
#include "engine/geometry/vec3.hpp"
#include "engine/visibility/sky_sampling.hpp"

namespace uvdose::visibility {

struct ViewFactors {
  std::vector<float> f_sky, f_gnd;  // one per vertex; 1 - f_sky - f_gnd is what the body and occluders fill
  // M = (1/pi) Int_sky V max(0, n.w) cos(theta_w) dw per vertex, from the same rays as f_sky: the
  // zenith moment an anisotropic sky's gradient term needs (engine/sky/sky_model.hpp). 0 <= M <= f_sky.
  std::vector<float> sky_zenith_moment;
};

// Every function here takes `origins`, one per vertex (visibility::ray_origins(mesh)), and a mesh in
// the scene's frame (RayScene: the first mesh's). A vertex below the ground sees only ground; one on
// it (z = 0, its origin a few ULPs under) sees ground downwards and traces upwards.

// How the rays' counts become factors. `exact` (the default): the shares of sky and ground of the
// vertex's hemisphere are known exactly, (1 +- n_z)/2, and the rays estimate the free fraction of
// each (post-stratification on the horizon); `sampled`: plain fractions of all rays, kept for
// the benchmark's comparison.
enum class HorizonSplit { exact, sampled };

// Cosine-weighted Owen-scrambled Sobol directions per vertex (vertex i always gets the same
// sequence for a given sampling.scramble_seed, whatever the thread count; the adaptive estimator takes a prefix of it, so one vertex's
// rays never depend on another's). Vertices with a zero `mask` entry get 0 and cast no ray. With
// `exact`, the sky's zenith moment is post-stratified too: the free-plane value
// sky::free_plane_zenith_moment(n_z) times the cos(theta)-weighted free fraction of the rising rays.
//
// Adaptive stop rule: after each round (the pilot counts as the rounds 32 and 64) the estimates of
// F_sky and F_gnd from all n rays so far are compared with those from the first n/2 (a scrambled
// Sobol prefix of a power of two is itself a stratified set, so the two are estimates of the same
// vertex, the larger one the better); the vertex stops when both differences are within the target.
// Same bits on every run and thread count: a vertex's rounds depend only on its own rays.
ViewFactors compute_view_factors(RTCScene scene, const geometry::Mesh& mesh, const SkySampling& sampling,
                                 std::span<const geometry::Vec3f> origins, int threads,
                                 const std::vector<std::uint8_t>* mask = nullptr,
                                 HorizonSplit split = HorizonSplit::exact, std::uint64_t* rays_cast = nullptr);

// The fixed estimator with `directions` per vertex (the benchmark's and the oracles' comparison).
ViewFactors compute_view_factors(RTCScene scene, const geometry::Mesh& mesh, int directions,
                                 std::span<const geometry::Vec3f> origins, int threads,
                                 const std::vector<std::uint8_t>* mask = nullptr,
                                 HorizonSplit split = HorizonSplit::exact);

// The paper's estimator, as the benchmark baseline: a regular (zenith x azimuth) grid of cells over each
// hemisphere of the world, each cell represented by its barycentre direction and weighted by its solid
// angle times the cosine to the normal. `cells_per_hemisphere` is rounded to rings x 4 rings sectors.
ViewFactors compute_view_factors_grid(RTCScene scene, const geometry::Mesh& mesh, int cells_per_hemisphere,
                                      std::span<const geometry::Vec3f> origins, int threads);

// V(x, s) in {0, 1} per vertex for the unit direction `to_sun` (same frame as the mesh). With
// `cull_facing_away`, vertices with n.s <= 0 cast no ray and get 0 (their direct term is 0 anyway).
// Vertices with a zero `mask` entry get 0. Returns the number of rays cast.
std::size_t direct_visibility(RTCScene scene, const geometry::Mesh& mesh, geometry::Vec3 to_sun,
                              std::span<const geometry::Vec3f> origins, int threads, const std::vector<std::uint8_t>* mask, bool cull_facing_away,
                              std::vector<float>& visible);

}  // namespace uvdose::visibility
