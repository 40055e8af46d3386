// The view factors' ground side on a prefix of each vertex's directions (SkySampling::ground_directions):
// F_sky and the zenith moment keep the full pass's bits, F_gnd is the prefix's, fewer rays are cast,
// a vertex whose last batches cast nothing still gets its counts, and the rule that sizes the side.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <numbers>
#include <vector>

#include "engine/visibility/embree_scene.hpp"
#include "engine/visibility/ray_origins.hpp"
#include "engine/visibility/sky_sampling.hpp"
#include "engine/visibility/view_factors.hpp"
#include "tests/engine/geometry/test_meshes.hpp"

namespace uvdose::visibility {
namespace {

using geometry::Mesh;
namespace gt = geometry::testing;

struct Scene {
  Mesh mesh;
  std::shared_ptr<EmbreeDevice> device;
  std::unique_ptr<RayScene> scene;
  std::vector<geometry::Vec3f> origins;
  explicit Scene(Mesh m) : mesh(std::move(m)) {
    device = EmbreeDevice::create(2).value();
    std::vector<const Mesh*> meshes{&mesh};
    scene = RayScene::build(device, meshes).value();
    origins = ray_origins(mesh);
  }
  ViewFactors run(int directions, int ground, int threads = 2, std::uint64_t* cast = nullptr) const {
    SkySampling s;
    s.directions = directions;
    s.ground_directions = ground;
    return compute_view_factors(scene->get(), mesh, s, origins, threads, nullptr, HorizonSplit::exact, cast);
  }
};

Mesh sphere_over_tube() {  // partly blocked vertices on both sides of every horizon
  Mesh m = gt::icosphere(3, 0.5, {0, 0, 1});
  geometry::append(m, gt::tube(0.2, 0.0, 2.0, 64, 8));
  return m;
}

TEST(GroundDirections, TheSkyKeepsTheFullPassBitsAndTheGroundIsThePrefixs) {
  const Scene sc(sphere_over_tube());
  std::uint64_t cast_all = 0, cast_split = 0;
  const ViewFactors all = sc.run(512, 0, 2, &cast_all), split = sc.run(512, 128, 2, &cast_split);
  const ViewFactors prefix = sc.run(128, 0);
  EXPECT_EQ(split.f_sky, all.f_sky);
  EXPECT_EQ(split.sky_zenith_moment, all.sky_zenith_moment);
  std::size_t differ_from_all = 0;
  for (std::size_t v = 0; v < sc.mesh.vertex_count(); ++v) {
    // The prefix's F_gnd, but for the rounding of the cap 1 - F_sky (F_sky is the full pass's) and
    // at vertices facing nearly up, whose prefix may hold no descending ray: their side is then
    // taken as free as all rays are, and all rays differ.
    if (sc.mesh.normals[v][2] < 0.9f) {
      ASSERT_NEAR(split.f_gnd[v], prefix.f_gnd[v], 1e-6) << "vertex " << v;
    }
    differ_from_all += split.f_gnd[v] != all.f_gnd[v];
  }
  EXPECT_GT(differ_from_all, sc.mesh.vertex_count() / 4);  // the ground side did take fewer rays
  // The descending directions past the prefix (about half of the last 384) were not cast.
  const double saved = double(cast_all - cast_split) / double(sc.mesh.vertex_count());
  EXPECT_GT(saved, 0.3 * 384);
  EXPECT_LT(saved, 0.7 * 384);
}

TEST(GroundDirections, SameBitsOnEveryThreadCount) {
  const Scene sc(sphere_over_tube());
  const ViewFactors one = sc.run(512, 64, 1), two = sc.run(512, 64, 2), four = sc.run(512, 64, 4);
  EXPECT_EQ(one.f_sky, two.f_sky);
  EXPECT_EQ(one.f_gnd, two.f_gnd);
  EXPECT_EQ(one.f_gnd, four.f_gnd);
  EXPECT_EQ(one.sky_zenith_moment, four.sky_zenith_moment);
}

// A plane facing straight down: every direction descends, so past the ground's prefix a vertex
// writes no ray at all. With 2,048 directions and a prefix of 1,024, its first four batches fill a
// stream, the stream is cast before the fifth, and the last four write nothing: the counts of the
// first four must still reach the vertex (they once did not: F_gnd came out 0 for a free plane).
TEST(GroundDirections, AVertexWhoseLastBatchesCastNothingKeepsItsCounts) {
  const Scene sc(gt::tilted_plane(0.5, 1, 180, {0, 0, 1}));
  for (std::size_t v = 0; v < sc.mesh.vertex_count(); ++v) ASSERT_LT(sc.mesh.normals[v][2], -0.999f);
  std::uint64_t cast = 0;
  const ViewFactors vf = sc.run(2048, 1024, 1, &cast);
  for (std::size_t v = 0; v < sc.mesh.vertex_count(); ++v) {
    EXPECT_NEAR(vf.f_gnd[v], 1.0, 1e-4) << "vertex " << v;  // nothing under the plane but the ground
    EXPECT_LT(vf.f_sky[v], 1e-4) << "vertex " << v;
  }
  EXPECT_GE(cast, 1024u * sc.mesh.vertex_count());
  EXPECT_LT(cast, 1100u * sc.mesh.vertex_count());  // past the prefix, only a grazing ray may rise
}

// The oracles on the ground side's prefix, at the tolerance of its M rays (visibility_test.cpp's
// 6-sigma bound of a binomial fraction, with Sobol's excess).
double tolerance(double p, int n) { return 6.0 * std::sqrt(std::numbers::e * std::max(p * (1 - p), 1.0 / n) / n); }

// The pit turned over: a tiny plate facing down at the top of an open tube of radius R and height
// H standing on the ground sees the ground's disc at the tube's foot, F_gnd = R^2 / (R^2 + H^2),
// and the tube's inside elsewhere.
TEST(GroundDirections, ThePlateOverATubeSeesTheDiscOfGroundAtItsFoot) {
  const double r = 1.0, h = 1.5;
  const Mesh wall = gt::tube(r, 0.0, h, 256, 4, true);
  Scene sc(gt::tilted_plane(0.002, 2, 180, {0, 0, h - 1e-3}));
  std::vector<const Mesh*> meshes{&wall};
  sc.scene = RayScene::build(sc.device, meshes).value();  // only the tube is in the way
  const int n = 8192, m = 1024;
  const ViewFactors vf = sc.run(n, m);
  const double expected = r * r / (r * r + (h - 1e-3) * (h - 1e-3));
  for (std::size_t i = 0; i < sc.mesh.vertex_count(); ++i) {
    EXPECT_NEAR(vf.f_gnd[i], expected, tolerance(expected, m)) << i;
    EXPECT_LT(vf.f_sky[i], 1e-4) << i;
  }
}

// Convex meshes block none of their own rays: both sides are the tilted plane's exactly, whatever M.
TEST(GroundDirections, ConvexMeshesKeepTheTiltedPlaneFormula) {
  for (const Mesh& mesh : {gt::icosphere(3, 0.5, {0, 0, 1}), gt::cube(0.8, 6, {-0.4, -0.4, 0.3})}) {
    const Scene sc(mesh);
    const ViewFactors vf = sc.run(512, 32);
    for (std::size_t i = 0; i < sc.mesh.vertex_count(); ++i) {
      const double sky = (1 + sc.mesh.normals[i][2]) / 2;
      ASSERT_NEAR(vf.f_sky[i], sky, 1e-6) << "vertex " << i;
      ASSERT_NEAR(vf.f_gnd[i], 1 - sky, 1e-6) << "vertex " << i;
    }
  }
}

TEST(GroundDirections, TheRuleGivesTheGroundSideItsShareOfTheDoseError) {
  // 1.34 (albedo / 0.55)^0.8 at the nearest power of two, from 1/16 of the directions to all.
  EXPECT_EQ(ground_directions_for(512, 0.03), 64);   // grass: 0.13 -> 1/8
  EXPECT_EQ(ground_directions_for(512, 0.10), 128);  // 0.34 -> 1/4
  EXPECT_EQ(ground_directions_for(512, 0.20), 256);  // 0.60 -> 1/2
  EXPECT_EQ(ground_directions_for(512, 0.35), 512);  // 0.94 -> all
  EXPECT_EQ(ground_directions_for(512, 0.80), 512);  // snow: all
  EXPECT_EQ(ground_directions_for(512, 0.0), 16);    // no reflected term: the floor of 16
  EXPECT_EQ(ground_directions_for(4096, 0.001), 256);  // at least 1/16
  EXPECT_EQ(ground_directions_for(64, 0.03), 16);    // at least 16
  EXPECT_EQ(ground_directions_for(8, 0.03), 8);      // never more than all
  EXPECT_EQ(ground_directions_for(512, std::nan("")), 16);
  // The side SkySampling casts: 0 and anything from `directions` up are all of them.
  EXPECT_EQ(ground_directions_of(SkySampling{Estimator::fixed, 256, 0, 0, 0}), 256u);
  EXPECT_EQ(ground_directions_of(SkySampling{Estimator::fixed, 256, 0, 0, 1000}), 256u);
  EXPECT_EQ(ground_directions_of(SkySampling{Estimator::fixed, 256, 0, 0, 32}), 32u);
}

}  // namespace
}  // namespace uvdose::visibility
