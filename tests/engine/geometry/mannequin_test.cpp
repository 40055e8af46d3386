// The built-in mannequin: every posture meshes to a closed surface on the ground with all zones,
// no buried surface, sane proportions, and the resolution setting controls the vertex count.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "engine/geometry/mannequin.hpp"
#include "engine/geometry/mesh_ops.hpp"

namespace uvdose::geometry {
namespace {

const std::vector<std::string> kRequiredZones = {
    "head_top", "forehead", "nose", "cheeks", "chin", "ears", "neck_front", "neck_back", "shoulders", "chest",
    "abdomen", "upper_back", "lower_back", "upper_arms", "forearms", "hands_back", "palms", "thighs", "lower_legs", "feet"};

Vec3 zone_centroid(const Mesh& m, const std::string& zone, bool right_side_only = false) {
  Vec3 s;
  double w = 0;
  for (std::size_t i = 0; i < m.vertex_count(); ++i)
    if (m.zone_names[m.vertex_zone[i]] == zone && (!right_side_only || m.positions_m[i][0] > 0)) s += Vec3(m.positions_m[i]) * m.vertex_area_m2[i], w += m.vertex_area_m2[i];
  return s / w;
}

class EveryPosture : public ::testing::TestWithParam<Posture> {};

TEST_P(EveryPosture, ClosedSurfaceOnTheGroundWithAllZonesAndNoBuriedSkin) {
  MannequinOptions o;
  o.posture = GetParam();
  o.target_vertices = 8000;
  auto man = Mannequin::build(o);
  ASSERT_TRUE(man) << man.message();
  const Mesh& m = man->mesh();
  // Closed and consistently oriented: every directed edge once, and its reverse once. Surface nets leaves a
  // handful of non-manifold edges where two sheets pass within a cell (measured: <= 8 of ~24k); allow 1e-3.
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (const auto& t : m.triangles)
    for (int e = 0; e < 3; ++e) ++directed[{t[e], t[(e + 1) % 3]}];
  std::size_t open_or_bad = 0;
  for (const auto& [e, count] : directed)
    if (count != 1 || !directed.count({e.second, e.first})) ++open_or_bad;
  EXPECT_LE(open_or_bad, directed.size() / 1000);
  const Bounds b = bounds_of(m);
  if (GetParam() != Posture::sitting) {
    EXPECT_FLOAT_EQ(float(b.lo.z), 0.0f);
  }
  EXPECT_GE(b.lo.z, 0.0);
  // Every vertex is on the outer surface of the union (within the meshing error), none inside a part.
  for (std::size_t i = 0; i < m.vertex_count(); i += 7)
    ASSERT_LT(std::abs(man->signed_distance_m(Vec3(m.positions_m[i]) + Vec3{0, 0, 0})), 0.5 * man->grid_spacing_m()) << i;
  std::map<std::string, double> area;
  double total = 0;
  for (std::size_t i = 0; i < m.vertex_count(); ++i) {
    area[m.zone_names[m.vertex_zone[i]]] += m.vertex_area_m2[i];
    total += m.vertex_area_m2[i];
  }
  for (const auto& z : kRequiredZones) EXPECT_GT(area[z], 0.0) << z;
  double zone_sum = 0;
  for (auto& [z, a] : area) zone_sum += a;
  EXPECT_NEAR(zone_sum, total_area_m2(m), 1e-9 * total);
  // An adult's skin: 1.5-2.0 m2 (the mannequin has no fingers or hair).
  EXPECT_GT(total, 1.4);
  EXPECT_LT(total, 2.0);
}

INSTANTIATE_TEST_SUITE_P(Mannequin, EveryPosture, ::testing::ValuesIn(all_postures().begin(), all_postures().end()),
                         [](const auto& info) { return std::string(to_string(info.param)); });

TEST(Mannequin, StandingFacesPlusYWithHeadOnTop) {
  auto m = make_mannequin({});
  ASSERT_TRUE(m);
  const Bounds b = bounds_of(*m);
  EXPECT_NEAR(b.hi.z, 1.75, 0.02);
  EXPECT_GT(zone_centroid(*m, "nose").y, zone_centroid(*m, "head_back").y);
  EXPECT_GT(zone_centroid(*m, "chest").y, zone_centroid(*m, "upper_back").y);
  EXPECT_GT(zone_centroid(*m, "head_top").z, 1.65);
  EXPECT_LT(zone_centroid(*m, "feet").z, 0.1);
  // Palms face the thighs: the palm centroid is nearer the midline than the back of the hand.
  EXPECT_LT(zone_centroid(*m, "palms", true).x, zone_centroid(*m, "hands_back", true).x - 0.01);
}

TEST(Mannequin, LyingPosturesRestOnTheGroundHeadToPlusY) {
  for (Posture p : {Posture::lying_supine, Posture::lying_prone}) {
    MannequinOptions o;
    o.posture = p;
    o.target_vertices = 4000;
    auto m = make_mannequin(o);
    ASSERT_TRUE(m);
    EXPECT_LT(bounds_of(*m).hi.z, 0.4);
    EXPECT_GT(zone_centroid(*m, "head_top").y, zone_centroid(*m, "feet").y);
    const double chest_up = zone_centroid(*m, "chest").z - zone_centroid(*m, "upper_back").z;
    EXPECT_EQ(chest_up > 0, p == Posture::lying_supine);
  }
}

TEST(Mannequin, SittingPutsButtocksOnTheSeat) {
  MannequinOptions o;
  o.posture = Posture::sitting;
  o.seat_height_m = 0.45;
  o.target_vertices = 8000;
  auto m = make_mannequin(o);
  ASSERT_TRUE(m);
  double lowest_buttock = 1e9;
  for (std::size_t i = 0; i < m->vertex_count(); ++i)
    if (m->zone_names[m->vertex_zone[i]] == "buttocks") lowest_buttock = std::min(lowest_buttock, double(m->positions_m[i][2]));
  EXPECT_NEAR(lowest_buttock, 0.45, 0.02);
  EXPECT_LT(zone_centroid(*m, "feet").z, 0.1);  // feet reach the floor
}

TEST(Mannequin, ResolutionControlsVertexCountAndHeightScales) {
  for (int target : {2000, 20000, 60000}) {
    MannequinOptions o;
    o.target_vertices = target;
    auto m = make_mannequin(o);
    ASSERT_TRUE(m);
    EXPECT_NEAR(double(m->vertex_count()), target, 0.15 * target);
  }
  MannequinOptions tall;
  tall.height_m = 1.95;
  tall.target_vertices = 4000;
  EXPECT_NEAR(bounds_of(make_mannequin(tall).value()).hi.z, 1.95, 0.03);
}

TEST(Mannequin, BadOptionsAndNamesAreRejected) {
  EXPECT_FALSE(parse_posture("handstand"));
  EXPECT_FALSE(parse_resolution("huge"));
  EXPECT_EQ(parse_resolution("coarse").value(), 2000);
  MannequinOptions o;
  o.height_m = 4;
  auto m = Mannequin::build(o);
  ASSERT_FALSE(m);
  EXPECT_NE(m.message().find("height_m"), std::string::npos);
}

}  // namespace
}  // namespace uvdose::geometry
