// The view factors' hemisphere rays: the writer's rays are the vertex's sequence in a sweep order
// that keeps neighbours close, outcomes count by the horizon, and writing, casting ray by ray and
// counting reproduces compute_view_factors to the bit (the contract bench_view_factor_casts uses).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "engine/visibility/embree_scene.hpp"
#include "engine/visibility/hemisphere_rays.hpp"
#include "engine/visibility/ray_origins.hpp"
#include "engine/visibility/view_factors.hpp"
#include "tests/engine/geometry/test_meshes.hpp"

namespace uvdose::visibility {
namespace {

using geometry::Mesh;
namespace gt = geometry::testing;
constexpr float kInf = std::numeric_limits<float>::infinity();

std::array<float, 3> direction(const RTCRay& r) { return {r.dir_x, r.dir_y, r.dir_z}; }

double mean_step(const std::vector<std::array<float, 3>>& d) {
  double sum = 0;
  for (std::size_t k = 1; k < d.size(); ++k)
    sum += std::hypot(d[k][0] - d[k - 1][0], d[k][1] - d[k - 1][1], d[k][2] - d[k - 1][2]);
  return sum / double(d.size() - 1);
}

TEST(HemisphereRays, TheWriterWritesTheVertexsSequenceInASweepThatKeepsNeighboursClose) {
  const Mesh mesh = gt::icosphere(2, 0.5, {0, 0, 1});
  const auto origins = ray_origins(mesh);
  const SobolTable sobol(256);
  HemisphereRayWriter writer(sobol);
  const std::size_t v = 7;
  const HemisphereVertex vertex = hemisphere_vertex(mesh, origins, v);
  std::vector<RTCRay> swept(256);
  std::vector<float> dir_z(256);
  HemisphereTally tally;
  writer.write(vertex, 0, 256, swept.data(), dir_z.data(), tally);
  EXPECT_EQ(tally.cast, 256u);
  // The same directions one index at a time: the sequence order.
  std::vector<std::array<float, 3>> in_sequence, in_sweep;
  std::uint32_t up = 0;
  for (std::uint32_t i = 0; i < 256; ++i) {
    RTCRay r;
    float z;
    HemisphereTally one;
    writer.write(vertex, i, 1, &r, &z, one);
    in_sequence.push_back(direction(r));
    up += z >= 0;
  }
  EXPECT_EQ(tally.up, up);
  const geometry::Vec3 n(mesh.normals[v]);
  for (std::size_t k = 0; k < swept.size(); ++k) {
    const RTCRay& r = swept[k];
    EXPECT_EQ(r.org_x, origins[v][0]);
    EXPECT_EQ(r.org_y, origins[v][1]);
    EXPECT_EQ(r.org_z, origins[v][2]);
    EXPECT_EQ(r.dir_z, dir_z[k]);
    EXPECT_GT(n.x * r.dir_x + n.y * r.dir_y + n.z * r.dir_z, 0.0);
    in_sweep.push_back(direction(r));
  }
  // The sweep is what makes neighbouring rays coherent: far shorter steps than the sequence's.
  EXPECT_LT(mean_step(in_sweep), 0.5 * mean_step(in_sequence));
  std::sort(in_sequence.begin(), in_sequence.end());
  std::sort(in_sweep.begin(), in_sweep.end());
  EXPECT_EQ(in_sweep, in_sequence);
}

TEST(HemisphereRays, OutcomesCountFreeRaysBySideAndSkipOccludedOnes) {
  std::vector<RTCRay> rays(4);
  const std::vector<float> dir_z{0.5f, -0.25f, 0.75f, -0.5f};
  for (std::size_t j = 0; j < rays.size(); ++j) set_occlusion_ray(rays[j], {0, 0, 1}, {0, 0, dir_z[j]}, kInf);
  rays[2].tfar = -kInf, rays[3].tfar = -kInf;  // what Embree leaves in an occluded ray
  HemisphereTally tally;
  count_outcomes(rays.data(), dir_z.data(), 4, tally);
  EXPECT_EQ(tally.sky, 1u);
  EXPECT_EQ(tally.ground, 1u);
  EXPECT_EQ(tally.sky_z, 0.5);
}

TEST(HemisphereRays, WritingCastingOneByOneAndCountingGivesComputeViewFactorsBits) {
  // A sphere above a tube: partly blocked vertices on both, as in the thread-count test.
  Mesh mesh = gt::icosphere(3, 0.5, {0, 0, 1});
  geometry::append(mesh, gt::tube(0.2, 0.0, 2.0, 64, 8));
  auto device = EmbreeDevice::create(1).value();
  std::vector<const Mesh*> meshes{&mesh};
  auto scene = RayScene::build(device, meshes).value();
  const auto origins = ray_origins(mesh);
  const int n = 300;  // two batches, the second partial
  const ViewFactors engine = compute_view_factors(scene->get(), mesh, n, origins, 2);

  const SobolTable sobol(n);
  HemisphereRayWriter writer(sobol);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  std::vector<RTCRay> rays(kHemisphereBatch);
  std::vector<float> dir_z(kHemisphereBatch);
  std::uint64_t occluded = 0;
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
    const HemisphereVertex vertex = hemisphere_vertex(mesh, origins, v);
    HemisphereTally tally;
    for (std::uint32_t i0 = 0; i0 < std::uint32_t(n); i0 += std::uint32_t(kHemisphereBatch)) {
      const auto m = std::min<std::uint32_t>(std::uint32_t(kHemisphereBatch), std::uint32_t(n) - i0);
      writer.write(vertex, i0, m, rays.data(), dir_z.data(), tally);
      for (std::uint32_t j = 0; j < m; ++j) {
        rtcOccluded1(scene->get(), &context, &rays[j]);
        occluded += rays[j].tfar == -kInf;
      }
      count_outcomes(rays.data(), dir_z.data(), m, tally);
    }
    const HemisphereEstimate e = estimate_of(tally, vertex.frame, HorizonSplit::exact);
    ASSERT_EQ(e.f_sky, engine.f_sky[v]) << "vertex " << v;
    ASSERT_EQ(e.f_gnd, engine.f_gnd[v]) << "vertex " << v;
    ASSERT_EQ(e.moment, engine.sky_zenith_moment[v]) << "vertex " << v;
  }
  EXPECT_GT(occluded, 1000u);  // the scene blocks rays, so the casts had something to agree on
}

}  // namespace
}  // namespace uvdose::visibility
