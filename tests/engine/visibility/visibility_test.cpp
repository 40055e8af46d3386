// View factors and direct visibility against analytic oracles: convex shapes, a pit, a street
// canyon, sphere and cylinder direct means (fixed and adaptive estimators alike); thread-count
// independence, the mask, the adaptive estimator's determinism and ray budget, and the n.s culling.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <vector>

#include "engine/sky/sky_model.hpp"
#include "engine/visibility/embree_scene.hpp"
#include "engine/visibility/ray_origins.hpp"
#include "engine/visibility/view_factors.hpp"
#include "tests/engine/geometry/test_meshes.hpp"

namespace uvdose::visibility {
namespace {

using geometry::Mesh;
using geometry::Vec3;
namespace gt = geometry::testing;
constexpr double kPi = std::numbers::pi;

// Owen-scrambled (0,m,2)-nets have a variance at most e times the Monte Carlo variance p(1-p)/N
// (Owen 1997), so a 6-sigma bound per vertex is 6 sqrt(e p (1-p) / N); for the mean of V vertices with
// independent scrambles, divide by sqrt(V).
double vertex_tolerance(double p, int n) { return 6.0 * std::sqrt(std::numbers::e * std::max(p * (1 - p), 1.0 / n) / n); }

std::shared_ptr<EmbreeDevice> device() {
  static auto d = EmbreeDevice::create(2).value();
  return d;
}

std::unique_ptr<RayScene> scene_of(std::initializer_list<const Mesh*> meshes) {
  std::vector<const Mesh*> v(meshes);
  return RayScene::build(device(), v).value();
}

// Every vertex of a convex mesh: F_sky = (1 + cos b)/2, F_gnd = (1 - cos b)/2 with b the normal's tilt,
// and no ray may hit the mesh itself (F_sky + F_gnd == 1 to float rounding: one blocked ray would
// take 1/N).
// Both estimators keep the same tolerance (that of n rays; the adaptive one casts at most n).
constexpr Estimator kEstimators[] = {Estimator::fixed, Estimator::adaptive};

void expect_convex_oracle(const Mesh& mesh, int n) {
  for (const Estimator e : kEstimators) {
  SCOPED_TRACE(e == Estimator::fixed ? "fixed" : "adaptive");
  auto scene = scene_of({&mesh});
  const auto vf = compute_view_factors(scene->get(), mesh, SkySampling{e, n, 0.0}, ray_origins(mesh), 2);
  double sum_err = 0;
  for (std::size_t i = 0; i < mesh.vertex_count(); ++i) {
    const double cosb = mesh.normals[i][2];
    const double sky = (1 + cosb) / 2;
    ASSERT_NEAR(vf.f_sky[i] + vf.f_gnd[i], 1.0f, 1e-6) << "self-occlusion at vertex " << i;
    ASSERT_NEAR(vf.f_sky[i], sky, vertex_tolerance(sky, n)) << "vertex " << i;
    ASSERT_NEAR(vf.f_gnd[i], 1 - sky, vertex_tolerance(sky, n)) << "vertex " << i;
    sum_err += vf.f_sky[i] - sky;
  }
  const double v = double(mesh.vertex_count());
  EXPECT_NEAR(sum_err / v, 0.0, vertex_tolerance(0.5, n) / std::sqrt(v));
  }
}

TEST(ViewFactors, SphereMatchesTiltedPlaneFormulaWithoutSelfOcclusion) {
  expect_convex_oracle(gt::icosphere(3, 0.5, {0, 0, 1}), 256);
}

TEST(ViewFactors, CubeMatchesTiltedPlaneFormulaWithoutSelfOcclusion) {
  expect_convex_oracle(gt::cube(0.8, 6, {-0.4, -0.4, 0.3}), 256);
}

TEST(ViewFactors, TiltedPlanesMatchFormula) {
  for (double tilt : {0.0, 30.0, 60.0, 90.0, 135.0}) {
    SCOPED_TRACE(tilt);
    expect_convex_oracle(gt::tilted_plane(1.0, 8, tilt, {0, 0, 2}), 1024);
  }
}

TEST(ViewFactors, PitFloorSeesDiscOfSky) {
  // Floor point of a pit of radius R and depth H: F_sky = R^2 / (R^2 + H^2); built above the ground as an
  // open tube standing on z = 0 around a tiny upward-facing plate.
  const double r = 1.0, h = 1.5;
  const Mesh wall = gt::tube(r, 0.0, h, 256, 4, true);
  const Mesh floor = gt::tilted_plane(0.002, 2, 0, {0, 0, 1e-3});
  auto scene = scene_of({&wall});
  const int n = 65536;
  for (const Estimator e : kEstimators) {
  SCOPED_TRACE(e == Estimator::fixed ? "fixed" : "adaptive");
  const auto vf = compute_view_factors(scene->get(), floor, SkySampling{e, n, 0.0}, ray_origins(floor), 2);
  const double expected = r * r / (r * r + h * h);  // the plate sits 1 mm above the floor: negligible
  for (std::size_t i = 0; i < floor.vertex_count(); ++i) {
    EXPECT_NEAR(vf.f_sky[i], expected, vertex_tolerance(expected, n)) << i;
    EXPECT_EQ(vf.f_gnd[i], 0.0f);
    // The zenith moment of a disc of sky of half-angle t0: (1/pi) Int cos^2(theta) dw = (2/3)(1 - cos^3 t0).
    const double cos_t0 = h / std::sqrt(r * r + h * h);
    const double moment = 2.0 / 3.0 * (1 - cos_t0 * cos_t0 * cos_t0);
    EXPECT_NEAR(vf.sky_zenith_moment[i], moment, vertex_tolerance(expected, n)) << i;
  }
  }
}

TEST(ViewFactors, StreetCanyonFloorMatchesTwoDimensionalFormula) {
  // Walls 400 m long at 1 m (2 m high) and 2 m (1 m high) either side: F_sky = (cos a1 + cos a2) / 2.
  geometry::RawMesh raw;
  auto wall = [&](double x, double height) {
    const auto b = std::uint32_t(raw.positions_m.size());
    for (auto [y, z] : {std::pair{-200.0, 0.0}, {200.0, 0.0}, {200.0, height}, {-200.0, height}})
      raw.positions_m.push_back(Vec3{x, y, z}.to_float());
    raw.triangles.push_back({b, b + 1, b + 2});
    raw.triangles.push_back({b, b + 2, b + 3});
  };
  wall(-1.0, 2.0);
  wall(2.0, 1.0);
  const Mesh walls = gt::finished(std::move(raw));
  const Mesh floor = gt::tilted_plane(0.002, 2, 0, {0, 0, 1e-3});
  auto scene = scene_of({&walls});
  const int n = 65536;
  const double a1 = std::atan2(2.0, 1.0), a2 = std::atan2(1.0, 2.0);
  // 3-D walls of finite length L at distance d miss about d / L of the 2-D blockage: < 0.005 here.
  const double expected = (std::cos(a1) + std::cos(a2)) / 2;
  for (const Estimator e : kEstimators) {
    SCOPED_TRACE(e == Estimator::fixed ? "fixed" : "adaptive");
    const auto vf = compute_view_factors(scene->get(), floor, SkySampling{e, n, 0.0}, ray_origins(floor), 2);
    for (std::size_t i = 0; i < floor.vertex_count(); ++i)
      EXPECT_NEAR(vf.f_sky[i], expected, vertex_tolerance(expected, n) + 0.005) << i;
  }
}

// Area-weighted mean of max(0, n.s) V(s) over the vertices selected by `use`.
template <class Use>
double mean_direct(const Mesh& m, Vec3 s, Use use, bool cull, int threads = 2) {
  auto scene = scene_of({&m});
  std::vector<float> vis;
  direct_visibility(scene->get(), m, s, ray_origins(m), threads, nullptr, cull, vis);
  double num = 0, den = 0;
  for (std::size_t i = 0; i < m.vertex_count(); ++i) {
    if (!use(i)) continue;
    num += m.vertex_area_m2[i] * std::max(0.0, dot(Vec3(m.normals[i]), s)) * vis[i];
    den += m.vertex_area_m2[i];
  }
  return num / den;
}

Vec3 sun(double zenith_deg, double azimuth_deg) {
  const double z = zenith_deg * kPi / 180, a = azimuth_deg * kPi / 180;
  return {std::sin(z) * std::sin(a), std::sin(z) * std::cos(a), std::cos(z)};
}

TEST(DirectVisibility, SphereMeanIsQuarterOfDirectNormal) {
  const Mesh s = gt::icosphere(4, 0.5, {0, 0, 1});
  // Faceting of a level-4 icosphere (2562 vertices) moves the mean by well under 0.3 %.
  for (double z : {0.0, 35.0, 70.0}) {
    EXPECT_NEAR(mean_direct(s, sun(z, 120), [](auto) { return true; }, true), 0.25, 0.25 * 3e-3);
  }
}

TEST(DirectVisibility, VerticalCylinderSideMeanIsSinZenithOverPi) {
  const Mesh t = gt::tube(0.3, 0.5, 1.5, 180, 8);
  for (double z : {20.0, 50.0, 80.0}) {
    // 180 facets: the mean of max(0, cos) over the polygon differs from 1/pi by < 1e-4 relative.
    const double expected = std::sin(z * kPi / 180) / kPi;
    EXPECT_NEAR(mean_direct(t, sun(z, 33), [](auto) { return true; }, true), expected, expected * 1e-3);
  }
}

TEST(DirectVisibility, CullingFacingAwayChangesNothing) {
  const Mesh s = gt::icosphere(3, 0.5, {0, 0, 1});
  const Mesh t = gt::tube(0.2, 0.0, 2.0, 64, 8);
  auto scene = scene_of({&s, &t});
  Mesh both = s;
  geometry::append(both, t);
  for (double z : {10.0, 60.0, 89.0, 95.0}) {
    std::vector<float> culled, full;
    const auto n_culled = direct_visibility(scene->get(), both, sun(z, 200), ray_origins(both), 2, nullptr, true, culled);
    const auto n_full = direct_visibility(scene->get(), both, sun(z, 200), ray_origins(both), 2, nullptr, false, full);
    for (std::size_t i = 0; i < both.vertex_count(); ++i) {
      const double c = std::max(0.0, dot(Vec3(both.normals[i]), sun(z, 200)));
      ASSERT_EQ(c * culled[i], c * full[i]) << i;
    }
    if (z < 90) {
      EXPECT_LT(n_culled, n_full);
    }
  }
}

TEST(ViewFactors, OneThreadEqualsManyThreads) {
  const Mesh s = gt::icosphere(3, 0.5, {0, 0, 1});
  const Mesh t = gt::tube(0.2, 0.0, 2.0, 64, 8);
  Mesh both = s;
  geometry::append(both, t);
  auto scene = scene_of({&both});
  const auto one = compute_view_factors(scene->get(), both, 128, ray_origins(both), 1);
  const auto four = compute_view_factors(scene->get(), both, 128, ray_origins(both), 4);
  EXPECT_EQ(one.f_sky, four.f_sky);
  EXPECT_EQ(one.f_gnd, four.f_gnd);
  EXPECT_EQ(one.sky_zenith_moment, four.sky_zenith_moment);
  // The adaptive estimator: each vertex's rounds depend on its own rays only.
  const SkySampling adaptive{Estimator::adaptive, 1024, 0.0};
  std::uint64_t cast_one = 0, cast_four = 0, cast_again = 0;
  const auto a_one = compute_view_factors(scene->get(), both, adaptive, ray_origins(both), 1, nullptr, HorizonSplit::exact, &cast_one);
  const auto a_four = compute_view_factors(scene->get(), both, adaptive, ray_origins(both), 4, nullptr, HorizonSplit::exact, &cast_four);
  const auto a_again = compute_view_factors(scene->get(), both, adaptive, ray_origins(both), 2, nullptr, HorizonSplit::exact, &cast_again);
  EXPECT_EQ(a_one.f_sky, a_four.f_sky);
  EXPECT_EQ(a_one.f_gnd, a_four.f_gnd);
  EXPECT_EQ(a_one.sky_zenith_moment, a_four.sky_zenith_moment);
  EXPECT_EQ(a_one.f_sky, a_again.f_sky);
  EXPECT_EQ(a_one.sky_zenith_moment, a_again.sky_zenith_moment);
  EXPECT_EQ(cast_one, cast_four);
  EXPECT_EQ(cast_one, cast_again);
  std::vector<float> v1, v4;
  direct_visibility(scene->get(), both, sun(40, 10), ray_origins(both), 1, nullptr, true, v1);
  direct_visibility(scene->get(), both, sun(40, 10), ray_origins(both), 4, nullptr, true, v4);
  EXPECT_EQ(v1, v4);
}

// Several vertices' rays share a stream (the fixed estimator's, the adaptive pilot's): a vertex left
// out by the mask (here every third) casts nothing and gets 0, and every other vertex keeps its bits.
TEST(ViewFactors, AMaskedOutVertexCastsNothingAndTheOthersKeepTheirBits) {
  Mesh both = gt::icosphere(3, 0.5, {0, 0, 1});
  geometry::append(both, gt::tube(0.2, 0.0, 2.0, 64, 8));
  auto scene = scene_of({&both});
  const auto origins = ray_origins(both);
  std::vector<std::uint8_t> mask(both.vertex_count(), 1);
  for (std::size_t i = 0; i < mask.size(); i += 3) mask[i] = 0;
  for (const SkySampling sampling : {SkySampling{Estimator::fixed, 128, 0.0}, SkySampling{Estimator::fixed, 300, 0.0},
                                      SkySampling{Estimator::adaptive, 1024, 0.0}}) {
    SCOPED_TRACE(sampling.directions);
    const auto all = compute_view_factors(scene->get(), both, sampling, origins, 2);
    const auto some = compute_view_factors(scene->get(), both, sampling, origins, 2, &mask);
    for (std::size_t i = 0; i < mask.size(); ++i) {
      ASSERT_EQ(some.f_sky[i], mask[i] ? all.f_sky[i] : 0.0f) << "vertex " << i;
      ASSERT_EQ(some.f_gnd[i], mask[i] ? all.f_gnd[i] : 0.0f) << "vertex " << i;
      ASSERT_EQ(some.sky_zenith_moment[i], mask[i] ? all.sky_zenith_moment[i] : 0.0f) << "vertex " << i;
    }
  }
}

// The zenith moment by brute force: a midpoint grid of the upper hemisphere (0.25 deg rings, 0.5 deg
// sectors), one rtcOccluded1 per cell from the vertex's ray origin.
double brute_force_zenith_moment(RTCScene scene, const Mesh& m, std::size_t v, const geometry::Vec3f& origin) {
  const int rings = 360, sectors = 720;
  const Vec3 n(m.normals[v]);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  double sum = 0;
  for (int i = 0; i < rings; ++i) {
    const double t0 = i * (kPi / 2) / rings, t1 = t0 + (kPi / 2) / rings, t = (t0 + t1) / 2;
    const double solid = (std::cos(t0) - std::cos(t1)) * 2 * kPi / sectors;
    for (int j = 0; j < sectors; ++j) {
      const double p = (j + 0.5) * 2 * kPi / sectors;
      const Vec3 w{std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
      const double cosine = dot(n, w);
      if (cosine <= 0) continue;
      RTCRay ray{};
      ray.org_x = origin[0], ray.org_y = origin[1], ray.org_z = origin[2];
      ray.dir_x = float(w.x), ray.dir_y = float(w.y), ray.dir_z = float(w.z);
      ray.tnear = 0, ray.tfar = std::numeric_limits<float>::infinity(), ray.mask = 0xffffffffu;
      rtcOccluded1(scene, &context, &ray);
      if (ray.tfar >= 0) sum += cosine * std::cos(t) * solid;
    }
  }
  return sum / kPi;
}

TEST(ViewFactors, TheZenithMomentMatchesABruteForceIntegralBesideABlock) {
  // A plate tilted 40 deg beside a 1 m block that hides part of its sky: the estimate (exact split
  // and plain fractions) against the brute-force integral at every vertex.
  const Mesh block = gt::cube(1.0, 2, {-0.5, 0.25, 0.0});
  const Mesh plate = gt::tilted_plane(0.2, 2, 40, {0, 0, 0.4});
  auto scene = scene_of({&block});
  const int n = 65536;
  const auto origins = ray_origins(plate);
  const auto exact = compute_view_factors(scene->get(), plate, n, origins, 2);
  const auto sampled = compute_view_factors(scene->get(), plate, n, origins, 2, nullptr, HorizonSplit::sampled);
  double hidden = 0;
  for (std::size_t i = 0; i < plate.vertex_count(); ++i) {
    const double reference = brute_force_zenith_moment(scene->get(), plate, i, origins[i]);
    const double free_plane = sky::free_plane_zenith_moment(plate.normals[i][2]);
    hidden = std::max(hidden, free_plane - reference);
    EXPECT_NEAR(exact.sky_zenith_moment[i], reference, vertex_tolerance(0.5, n) + 2e-3) << i;
    EXPECT_NEAR(sampled.sky_zenith_moment[i], reference, vertex_tolerance(0.5, n) + 2e-3) << i;
  }
  EXPECT_GT(hidden, 0.05);  // the block matters: a test that the free-plane value would fail
}

TEST(ViewFactors, TheHorizonSplitIsExactWhereNothingIsInTheWay) {
  // Post-stratification on the horizon: an unobstructed vertex gets the tilted-plane value from
  // 16 rays, where plain fractions of the rays are off by up to about 1/sqrt(16).
  const Mesh s = gt::icosphere(3, 0.5, {0, 0, 1});
  auto scene = scene_of({&s});
  const auto exact = compute_view_factors(scene->get(), s, 16, ray_origins(s), 2);
  const auto sampled = compute_view_factors(scene->get(), s, 16, ray_origins(s), 2, nullptr, HorizonSplit::sampled);
  double worst_sampled = 0;
  for (std::size_t i = 0; i < s.vertex_count(); ++i) {
    const double sky = (1 + double(s.normals[i][2])) / 2;
    ASSERT_NEAR(exact.f_sky[i], sky, 1e-6) << i;
    ASSERT_NEAR(exact.f_gnd[i], 1 - sky, 1e-6) << i;
    ASSERT_NEAR(exact.sky_zenith_moment[i], sky::free_plane_zenith_moment(s.normals[i][2]), 1e-6) << i;
    worst_sampled = std::max(worst_sampled, std::abs(sampled.f_sky[i] - sky));
  }
  EXPECT_GT(worst_sampled, 0.02);
}

TEST(ViewFactors, TheHorizonSplitLowersTheErrorOfAPartlyShadedScene) {
  // A sphere above a post: the post's top and the sphere's underside shade each other, the rest is
  // open. The split removes the error of the open vertices and does not add to the others'.
  const Mesh s = gt::icosphere(3, 0.5, {0, 0, 1});
  const Mesh t = gt::tube(0.2, 0.0, 0.45, 64, 8);
  Mesh both = s;
  geometry::append(both, t);
  auto scene = scene_of({&both});
  const auto origins = ray_origins(both);
  const auto reference = compute_view_factors(scene->get(), both, 16384, origins, 2);
  const auto exact = compute_view_factors(scene->get(), both, 64, origins, 2);
  const auto sampled = compute_view_factors(scene->get(), both, 64, origins, 2, nullptr, HorizonSplit::sampled);
  double all_exact = 0, all_sampled = 0, partly_exact = 0, partly_sampled = 0, partly = 0;
  for (std::size_t i = 0; i < both.vertex_count(); ++i) {
    const double de = std::pow(exact.f_sky[i] - reference.f_sky[i], 2), ds = std::pow(sampled.f_sky[i] - reference.f_sky[i], 2);
    all_exact += de, all_sampled += ds;
    const double r = reference.f_sky[i] + reference.f_gnd[i];
    if (r > 0.99 || r < 0.01) continue;
    ++partly, partly_exact += de, partly_sampled += ds;
  }
  ASSERT_GT(partly, 100);
  EXPECT_LT(std::sqrt(all_exact), 0.8 * std::sqrt(all_sampled));
  EXPECT_LT(std::sqrt(partly_exact), 1.15 * std::sqrt(partly_sampled));
}

TEST(ViewFactors, GridBaselineAgreesOnPlanes) {
  // The paper's grid method is biased by cell size; on a tilted plane 1024 cells stay within 0.02.
  for (double tilt : {0.0, 45.0, 90.0}) {
    const Mesh p = gt::tilted_plane(1.0, 2, tilt, {0, 0, 2});
    auto scene = scene_of({&p});
    const auto vf = compute_view_factors_grid(scene->get(), p, 1024, ray_origins(p), 1);
    const double sky = (1 + std::cos(tilt * kPi / 180)) / 2;
    for (std::size_t i = 0; i < p.vertex_count(); ++i) EXPECT_NEAR(vf.f_sky[i], sky, 0.02) << tilt;
  }
}

TEST(AdaptiveViewFactors, AnOpenVertexStopsAfterThePilotWithTheExactValue) {
  // Nothing in the way: the 32- and 64-ray estimates are both the tilted plane's (the horizon
  // split), so every vertex stops after the pilot, whatever the budget.
  const Mesh s = gt::icosphere(3, 0.5, {0, 0, 1});
  auto scene = scene_of({&s});
  std::uint64_t cast = 0;
  const auto vf = compute_view_factors(scene->get(), s, SkySampling{Estimator::adaptive, 4096, 0.0}, ray_origins(s), 2,
                                       nullptr, HorizonSplit::exact, &cast);
  EXPECT_EQ(cast, std::uint64_t(kAdaptivePilotDirections) * s.vertex_count());
  for (std::size_t i = 0; i < s.vertex_count(); ++i) ASSERT_NEAR(vf.f_sky[i], (1 + double(s.normals[i][2])) / 2, 1e-6) << i;
}

// A sphere above a post: the post's top and the sphere's underside shade each other, the rest is open.
struct ShadedScene {
  Mesh both;
  std::unique_ptr<RayScene> scene;
  std::vector<geometry::Vec3f> origins;
  ShadedScene() {
    both = gt::icosphere(3, 0.5, {0, 0, 1});
    geometry::append(both, gt::tube(0.2, 0.0, 0.45, 64, 8));
    scene = scene_of({&both});
    origins = ray_origins(both);
  }
};

double rms_sky_error(const ViewFactors& a, const ViewFactors& ref) {
  double sum = 0;
  for (std::size_t i = 0; i < ref.f_sky.size(); ++i) sum += std::pow(double(a.f_sky[i]) - ref.f_sky[i], 2);
  return std::sqrt(sum / double(ref.f_sky.size()));
}

// The fixed estimator's 8192-direction answer for the shaded scene, computed once for the tests below.
const ViewFactors& shaded_reference(const ShadedScene& sc) {
  static const ViewFactors reference = compute_view_factors(sc.scene->get(), sc.both, 8192, sc.origins, 2);
  return reference;
}

TEST(AdaptiveViewFactors, SpendsRaysWhereTheVertexIsPartlyBlockedAndMeetsItsTarget) {
  const ShadedScene sc;
  const std::size_t v = sc.both.vertex_count();
  std::uint64_t cast = 0;
  const SkySampling sampling{Estimator::adaptive, 1024, 0.0};
  const auto adaptive = compute_view_factors(sc.scene->get(), sc.both, sampling, sc.origins, 2, nullptr, HorizonSplit::exact, &cast);
  // More than the pilot somewhere, far less than the budget everywhere.
  EXPECT_GT(cast, std::uint64_t(kAdaptivePilotDirections) * v);
  EXPECT_LT(cast, std::uint64_t(1024) * v / 2);
  // The RMS over the vertices is within the per-vertex target (about 0.7 x target on the body).
  EXPECT_LT(rms_sky_error(adaptive, shaded_reference(sc)), effective_target_error(sampling));
}

TEST(AdaptiveViewFactors, ASmallerTargetCastsMoreRaysAndLowersTheError) {
  const ShadedScene sc;
  const ViewFactors& reference = shaded_reference(sc);
  std::uint64_t cast_loose = 0, cast_tight = 0;
  const auto loose = compute_view_factors(sc.scene->get(), sc.both, SkySampling{Estimator::adaptive, 2048, 0.02}, sc.origins, 2,
                                          nullptr, HorizonSplit::exact, &cast_loose);
  const auto tight = compute_view_factors(sc.scene->get(), sc.both, SkySampling{Estimator::adaptive, 2048, 0.002}, sc.origins,
                                          2, nullptr, HorizonSplit::exact, &cast_tight);
  EXPECT_GT(cast_tight, cast_loose);
  EXPECT_LT(rms_sky_error(tight, reference), rms_sky_error(loose, reference));
  // The target is what the RMS reaches, within the stop rule's factor: a vertex whose last two
  // estimates agreed to the target is rarely further than that from the converged value.
  EXPECT_LT(rms_sky_error(tight, reference), 0.002);
  EXPECT_LT(rms_sky_error(loose, reference), 0.02);
}

TEST(AdaptiveViewFactors, TheTargetDerivedFromTheBudgetFallsAsNToTheThreeQuarters) {
  EXPECT_NEAR(adaptive_target_error(512), 2 * 0.0027, 1e-12);
  EXPECT_NEAR(adaptive_target_error(512) / adaptive_target_error(8192), std::pow(16.0, 0.75), 1e-9);
  EXPECT_EQ(effective_target_error(SkySampling{Estimator::adaptive, 512, 0.001}), 0.001);
  EXPECT_EQ(effective_target_error(SkySampling{Estimator::adaptive, 512, 0.0}), adaptive_target_error(512));
}

}  // namespace
}  // namespace uvdose::visibility
