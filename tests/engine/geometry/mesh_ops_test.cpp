// Mesh finishing numerics: angle-weighted normals that do not depend on triangulation, a normal
// for vertices whose face normals cancel, orientation of closed meshes by signed volume (and
// counting of open ones that disagree), and frame-aware transforms and appends.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "engine/geometry/mesh_io.hpp"
#include "engine/geometry/mesh_ops.hpp"
#include "tests/engine/geometry/test_meshes.hpp"

namespace uvdose::geometry {
namespace {

// Unit cube [0,1]^3 with each face split into two triangles along one of its diagonals, chosen per
// face by `diagonal_bits`, wound outwards.
Mesh two_triangle_cube(unsigned diagonal_bits, bool inward = false) {
  RawMesh raw;
  for (int i = 0; i < 8; ++i) raw.positions_m.push_back({float(i & 1), float((i >> 1) & 1), float((i >> 2) & 1)});
  // Faces as corner quadruples in counter-clockwise order seen from outside.
  const std::uint32_t faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (int f = 0; f < 6; ++f) {
    const auto* q = faces[f];
    std::array<std::uint32_t, 3> t0, t1;
    if (diagonal_bits >> f & 1u) t0 = {q[0], q[1], q[2]}, t1 = {q[0], q[2], q[3]};
    else t0 = {q[0], q[1], q[3]}, t1 = {q[1], q[2], q[3]};
    if (inward) std::swap(t0[1], t0[2]), std::swap(t1[1], t1[2]);
    raw.triangles.push_back(t0);
    raw.triangles.push_back(t1);
  }
  return finish_mesh(std::move(raw), "cube").value();
}

TEST(MeshNormals, CubeCornersPointAlongTheDiagonalWhateverTheTriangulation) {
  // Area weights gave equivalent corners 0.905 and 0.787 of F_sky: the corner normal leaned towards
  // the face that happened to have two triangles there.
  for (unsigned bits : {0u, 0x15u, 0x2au, 0x3fu}) {
    const Mesh m = two_triangle_cube(bits);
    for (std::size_t i = 0; i < m.vertex_count(); ++i) {
      const auto& p = m.positions_m[i];
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(m.normals[i][c], (p[c] > 0.5f ? 1.0 : -1.0) / std::sqrt(3.0), 1e-6)
            << "diagonals " << bits << ", corner " << p[0] << p[1] << p[2];
    }
  }
}

TEST(MeshNormals, SubdividedFacesKeepTheirPlaneNormalAndEdgesTheBisector) {
  const Mesh m = testing::cube(1.0, 3, {0, 0, 0});
  for (std::size_t i = 0; i < m.vertex_count(); ++i) {
    const auto& p = m.positions_m[i];
    Vec3 expected;
    for (int c = 0; c < 3; ++c) {
      const double v = p[c] < 1e-6f ? -1 : p[c] > 1 - 1e-6f ? 1 : 0;
      (c == 0 ? expected.x : c == 1 ? expected.y : expected.z) = v;
    }
    expected = normalize(expected);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(m.normals[i][c], expected[c], 1e-6) << i;
  }
}

TEST(MeshNormals, VertexWhoseFaceNormalsCancelTakesAFacesNormal) {
  // A vertical fin in the plane x = 0 made of a sheet doubled back on itself (two triangles back to
  // back on the same corners) and a third on the shared edge (non-manifold): weighted normals cancel
  // exactly at the doubled triangle's corners. The old fallback there was +z, along the fin.
  RawMesh raw;
  raw.positions_m = {{0, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 1, 1.0f}};
  raw.triangles = {{0, 2, 1}, {0, 1, 2}, {1, 2, 3}};
  const Mesh m = finish_mesh(std::move(raw), "fold").value();
  for (std::size_t i = 0; i < m.vertex_count(); ++i) {
    const Vec3 n(m.normals[i]);
    EXPECT_NEAR(length(n), 1.0, 1e-6) << i;
    EXPECT_NEAR(std::abs(n.x), 1.0, 1e-6) << i;  // the normal of one of the faces there, not an arbitrary axis
  }
}

TEST(MeshOrientation, ClosedMeshWoundInwardsIsTurnedOutwards) {
  Mesh m = two_triangle_cube(0u, /*inward=*/true);
  EXPECT_GT(m.normals[0][0], 0.0f);  // corner (0,0,0) of the inward cube: its normal points into the cube
  const OrientReport r = orient_outward(m);
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.closed_components, 1u);
  EXPECT_EQ(r.flipped_components, 1u);
  EXPECT_EQ(r.open_components, 0u);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(m.normals[0][c], -1 / std::sqrt(3.0), 1e-6);
  // Already outwards: nothing changes.
  Mesh out = two_triangle_cube(0u);
  const OrientReport again = orient_outward(out);
  EXPECT_EQ(again.flipped_components, 0u);
}

TEST(MeshOrientation, OpenSheetWithADisagreeingTriangleIsCountedNotFlipped) {
  RawMesh raw;
  raw.positions_m = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0}};
  raw.triangles = {{0, 1, 2}, {0, 2, 3}, {1, 2, 4}};  // the third traverses edge 1-2 as the first does
  Mesh m = finish_mesh(std::move(raw), "sheet").value();
  const auto triangles = m.triangles;
  const OrientReport r = orient_outward(m);
  EXPECT_EQ(r.open_components, 1u);
  EXPECT_EQ(r.inconsistent_edges, 1u);
  EXPECT_EQ(m.triangles, triangles);
}

TEST(MeshOrientation, LoadMeshOrientsAnInwardObjAndFlipNormalsOverrides) {
  const auto path = (std::filesystem::temp_directory_path() / "uvdose_inward_cube.obj").string();
  {
    const Mesh inward = two_triangle_cube(0u, true);
    std::ofstream out(path);
    for (const auto& p : inward.positions_m) out << "v " << p[0] << ' ' << p[1] << ' ' << p[2] + 0.5 << '\n';
    for (const auto& t : inward.triangles) out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
  }
  auto m = load_mesh(path);
  ASSERT_TRUE(m) << m.message();
  for (std::size_t i = 0; i < m->vertex_count(); ++i) {
    const Vec3 outward = normalize(Vec3(m->positions_m[i]) - Vec3{0.5, 0.5, 1.0});
    EXPECT_GT(dot(Vec3(m->normals[i]), outward), 0.99) << i;
  }
  MeshLoadOptions o;
  o.flip_normals = true;  // the file's winding reversed: this file faces in, so it faces out
  auto flipped = load_mesh(path, o);
  ASSERT_TRUE(flipped);
  for (std::size_t i = 0; i < flipped->vertex_count(); ++i)
    EXPECT_GT(dot(Vec3(flipped->normals[i]), normalize(Vec3(flipped->positions_m[i]) - Vec3{0.5, 0.5, 1.0})), 0.99);
  std::filesystem::remove(path);
}

TEST(MeshFrames, TransformMovesTheFrameOriginAndAppendReexpressesPositions) {
  RawMesh raw;
  raw.triangles = {{0, 1, 2}};
  const std::vector<Vec3> world = {{1e6, 2e6, 0}, {1e6 + 0.001, 2e6, 0}, {1e6, 2e6 + 0.001, 0.0005}};
  ASSERT_TRUE(set_world_positions(raw, world, "tri"));
  Mesh m = finish_mesh(raw, "tri").value();
  EXPECT_NE(m.frame_origin_m[0], 0.0);
  transform(m, Mat3::identity(), {-1e6, -2e6, 1});
  for (std::size_t i = 0; i < 3; ++i) {
    const Vec3 w = world_position(m, i);
    double best = 1e300;
    for (const Vec3& q : world) best = std::min(best, length(w - (q + Vec3{-1e6, -2e6, 1})));
    EXPECT_LT(best, 1e-9) << i;  // the millimetre triangle is intact after moving 2,000 km
  }
  Mesh near_origin = testing::icosphere(0, 0.1, {0, 0, 1});
  const std::size_t before = near_origin.vertex_count();
  append(near_origin, m);
  for (std::size_t i = 0; i < 3; ++i) {
    const Vec3 w(near_origin.positions_m[before + i]);
    EXPECT_NEAR(w.z, 1.0, 1e-3);
    EXPECT_LT(std::abs(w.x) + std::abs(w.y), 0.01);
  }
}

}  // namespace
}  // namespace uvdose::geometry
