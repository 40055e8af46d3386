// The built-in mannequin: one rest-pose mesh skinned to every posture, so all postures share
// vertices, triangles and zones; each posture on the ground, facing +y, with all zones, sane
// proportions, bounded skinning distortion and a bounded fraction of skin buried in contacts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <set>
#include <tuple>

#include "engine/geometry/mannequin.hpp"
#include "engine/geometry/mesh_ops.hpp"
#include "engine/geometry/skinning.hpp"

namespace uvdose::geometry {
namespace {

const std::vector<std::string> kRequiredZones = {
    "head_top", "forehead", "nose", "cheeks", "chin", "ears", "neck_front", "neck_back", "shoulders", "chest",
    "abdomen", "upper_back", "lower_back", "upper_arms", "forearms", "hands_back", "palms", "thighs", "lower_legs", "feet"};

constexpr int kCoarse = 2000, kStandard = 20000;
constexpr double kPi = 3.14159265358979323846;

Vec3 zone_centroid(const Mesh& m, const std::string& zone, bool right_side_only = false) {
  Vec3 s;
  double w = 0;
  for (std::size_t i = 0; i < m.vertex_count(); ++i)
    if (m.zone_names[m.vertex_zone[i]] == zone && (!right_side_only || m.positions_m[i][0] > 0)) s += Vec3(m.positions_m[i]) * m.vertex_area_m2[i], w += m.vertex_area_m2[i];
  return s / w;
}

double zone_min_z(const Mesh& m, const std::string& zone) {
  double z = 1e9;
  for (std::size_t i = 0; i < m.vertex_count(); ++i)
    if (m.zone_names[m.vertex_zone[i]] == zone) z = std::min(z, double(m.positions_m[i][2]));
  return z;
}

Mannequin build(Posture posture, int target_vertices) {
  MannequinOptions o;
  o.posture = posture;
  o.target_vertices = target_vertices;
  auto m = Mannequin::build(o);
  EXPECT_TRUE(m) << m.message();
  return std::move(m.value());
}

Vec3 face_cross(const Mesh& m, const std::array<std::uint32_t, 3>& t) {
  const Vec3 a(m.positions_m[t[0]]), b(m.positions_m[t[1]]), c(m.positions_m[t[2]]);
  return cross(b - a, c - a);
}

// Skin "buried" this deep inside the posed union is in contact with another part. 1 cm is well
// beyond the rest mesh's distance to its own zero set (a few mm at coarse resolution) and the depth
// of the smooth-union fillet (blend radius / 4 = 6 mm), so skin on a part's own surface never counts.
constexpr double kBuriedDepthM = 0.01;

// Measured buried fractions, coarse / standard: standing 0 / 0, walking 0.23 % / 0.04 %, sitting 3.0 %
// / 2.7 %, kneeling 1.4 % / 1.4 %, bending 2.2 % / 1.9 %, lying supine 0 / 0, lying prone 0.8 % / 0.7 %
// (neck and ankles extended), arms raised 0.5 % / 0 (shoulder tops). Bounds leave some headroom.
double max_buried_fraction(Posture p) {
  switch (p) {
    case Posture::standing: return 0.001;
    case Posture::walking: return 0.005;
    case Posture::sitting: return 0.04;
    case Posture::kneeling: return 0.025;
    case Posture::bending: return 0.03;
    case Posture::lying_supine: return 0.001;
    case Posture::lying_prone: return 0.012;
    case Posture::arms_raised: return 0.008;
  }
  return 0;
}

double buried_area_fraction(const Mannequin& man) {
  const Mesh& m = man.mesh();
  double buried = 0, total = 0;
  for (std::size_t i = 0; i < m.vertex_count(); ++i) {
    total += m.vertex_area_m2[i];
    if (man.signed_distance_m(Vec3(m.positions_m[i])) < -kBuriedDepthM) buried += m.vertex_area_m2[i];
  }
  return buried / total;
}

// Triangles whose posed normal opposes the rest normal carried by the skinning rotation of their
// corners (folded over), or whose posed area vanished.
double inverted_triangle_fraction(const Mannequin& man) {
  const Mesh& rest = man.rest_mesh();
  const Mesh& posed = man.mesh();
  std::size_t inverted = 0;
  for (const auto& t : rest.triangles) {
    const Vec3 n_rest = normalize(face_cross(rest, t));
    Vec3 n_expected;
    for (auto v : t) n_expected += blended_transform(man.skin_weights(), v, man.bone_transforms()).rotation * n_rest;
    const Vec3 c = face_cross(posed, t);
    if (length(c) == 0 || dot(c, n_expected) <= 0) ++inverted;
  }
  return double(inverted) / rest.triangles.size();
}

struct EdgeStretch {
  double p001 = 0, p999 = 0, min = 0, max = 0;  // quantiles of posed / rest edge length
};
EdgeStretch edge_stretch(const Mannequin& man) {
  const Mesh& rest = man.rest_mesh();
  const Mesh& posed = man.mesh();
  std::set<std::pair<std::uint32_t, std::uint32_t>> edges;
  for (const auto& t : rest.triangles)
    for (int e = 0; e < 3; ++e) edges.insert(std::minmax(t[e], t[(e + 1) % 3]));
  // Surface nets leaves a few edges far shorter than a cell where the surface pinches; their ratio
  // says nothing about the skin (0.07 mm -> 2 mm reads as 30x), so only edges of a quarter cell or
  // more are measured.
  std::vector<double> ratio;
  for (const auto& [a, b] : edges) {
    const double rest_m = length(Vec3(rest.positions_m[a]) - Vec3(rest.positions_m[b]));
    if (rest_m >= 0.25 * man.grid_spacing_m())
      ratio.push_back(length(Vec3(posed.positions_m[a]) - Vec3(posed.positions_m[b])) / rest_m);
  }
  std::sort(ratio.begin(), ratio.end());
  auto q = [&](double f) { return ratio[std::size_t(f * (ratio.size() - 1))]; };
  return {q(0.001), q(0.999), ratio.front(), ratio.back()};
}

// ---------------------------------------------------------------------------------------------
// One topology for all postures.

class EveryResolution : public ::testing::TestWithParam<int> {};

TEST_P(EveryResolution, AllPosturesShareVerticesTrianglesAndZones) {
  const Mannequin first = build(Posture::standing, GetParam());
  for (Posture p : all_postures()) {
    const Mannequin other = build(p, GetParam());
    EXPECT_EQ(other.mesh().vertex_count(), first.mesh().vertex_count()) << to_string(p);
    EXPECT_TRUE(other.mesh().triangles == first.mesh().triangles) << to_string(p);
    EXPECT_TRUE(other.mesh().vertex_zone == first.mesh().vertex_zone) << to_string(p);
    EXPECT_EQ(other.mesh().zone_names, first.mesh().zone_names) << to_string(p);
    // The postures really differ: the arms move between standing and every other posture.
    if (p != Posture::standing) {
      EXPECT_NE(other.mesh().positions_m, first.mesh().positions_m) << to_string(p);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Mannequin, EveryResolution, ::testing::Values(kCoarse, kStandard));

TEST(Mannequin, PosturesOfOneBodyShareTheCachedRestMesh) {
  // One meshing serves every posture of a (height, build, resolution); another height meshes anew.
  const Mannequin a = build(Posture::kneeling, 3000), b = build(Posture::lying_prone, 3000);
  EXPECT_EQ(&a.rest_mesh(), &b.rest_mesh());
  MannequinOptions tall;
  tall.height_m = 1.90;
  tall.target_vertices = 3000;
  auto taller = Mannequin::build(tall);
  ASSERT_TRUE(taller) << taller.message();
  EXPECT_NE(&taller->rest_mesh(), &a.rest_mesh());
  EXPECT_NE(taller->rest_mesh().positions_m, a.rest_mesh().positions_m);
}

// ---------------------------------------------------------------------------------------------
// Every posture at coarse and standard resolution.

class EveryPosture : public ::testing::TestWithParam<std::tuple<Posture, int>> {};

TEST_P(EveryPosture, OnTheGroundFacingPlusYWithAllZonesAndSaneSkin) {
  const auto [posture, target] = GetParam();
  const Mannequin man = build(posture, target);
  const Mesh& m = man.mesh();
  ASSERT_EQ(m.normals.size(), m.vertex_count());
  ASSERT_EQ(m.vertex_area_m2.size(), m.vertex_count());
  for (std::size_t i = 0; i < m.vertex_count(); ++i) {
    for (int c = 0; c < 3; ++c) ASSERT_TRUE(std::isfinite(m.positions_m[i][c])) << i;
    ASSERT_NEAR(length(Vec3(m.normals[i])), 1.0, 1e-5) << i;
    ASSERT_TRUE(std::isfinite(m.vertex_area_m2[i])) << i;
  }
  const Bounds b = bounds_of(m);
  if (posture != Posture::sitting) {
    EXPECT_FLOAT_EQ(float(b.lo.z), 0.0f);
  }
  EXPECT_GE(b.lo.z, 0.0);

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
  // An adult's skin: 1.5-2.0 m2 (the mannequin has no fingers or hair); posing stretches it a little.
  EXPECT_GT(total, 1.4);
  EXPECT_LT(total, 2.0);

  // Facing +y: the face is ahead of the back of the head, the chest ahead of the upper back, the toes
  // ahead of the heels; lying postures have the head towards +y instead.
  const bool lying = posture == Posture::lying_supine || posture == Posture::lying_prone;
  if (lying) {
    EXPECT_GT(zone_centroid(m, "head_top").y, zone_centroid(m, "feet").y + 1.2);
  } else {
    EXPECT_GT(zone_centroid(m, "nose").y, zone_centroid(m, "head_back").y + 0.05);
    EXPECT_GT(zone_centroid(m, "chest").y, zone_centroid(m, "upper_back").y);
    EXPECT_GT(zone_centroid(m, "head_top").z, 0.9);
  }
  // Feet on the ground when standing on them (and when sitting on the default 0.45 m seat); kneeling
  // and lying rest on shins, knees and body instead, with the feet just above the ground.
  if (posture == Posture::kneeling || lying) {
    EXPECT_LT(zone_min_z(m, "feet"), 0.08);
  } else {
    EXPECT_LT(zone_min_z(m, "feet"), 0.01);
  }

  // Skinning quality (figures measured at coarse / standard resolution in the comments of the bounds).
  const double buried = buried_area_fraction(man), inverted = inverted_triangle_fraction(man);
  const EdgeStretch stretch = edge_stretch(man);
  std::cout << to_string(posture) << " @" << target << ": " << m.vertex_count() << " vertices, area " << total
            << " m2, buried " << buried << ", inverted " << inverted << ", edge ratio [" << stretch.min << ", "
            << stretch.p001 << " .. " << stretch.p999 << ", " << stretch.max << "]\n";
  EXPECT_LE(buried, max_buried_fraction(posture));
  // Contact postures do press skin together (kneeling: the backs of the thighs onto the calves).
  if (posture == Posture::sitting || posture == Posture::kneeling || posture == Posture::bending) {
    EXPECT_GT(buried, 0.005);
  }
  // Folded triangles sit in the creases of the most bent joints (hips when sitting, shoulders with the
  // arms raised): measured at most 0.33 % (arms raised, coarse) and 0.20 % (sitting, standard).
  EXPECT_LE(inverted, 0.005);
  // Edge lengths (edges of at least a quarter cell): 99.8 % of them within [0.31, 2.6] times their rest
  // length in every posture (measured), none beyond [0.07, 4.5]: armpits stretch when the arms are
  // raised, the groin when sitting; the rest is nearly rigid.
  EXPECT_GE(stretch.p001, 0.25);
  EXPECT_LE(stretch.p999, 3.0);
  EXPECT_GE(stretch.min, 0.05);
  EXPECT_LE(stretch.max, 5.0);
}

INSTANTIATE_TEST_SUITE_P(Mannequin, EveryPosture,
                         ::testing::Combine(::testing::ValuesIn(all_postures().begin(), all_postures().end()),
                                            ::testing::Values(kCoarse, kStandard)),
                         [](const auto& info) {
                           return std::string(to_string(std::get<0>(info.param))) + "_" + std::to_string(std::get<1>(info.param));
                         });

// ---------------------------------------------------------------------------------------------
// The rest pose and the skinning behind the postures.

MannequinOptions rest_options(int target_vertices) {
  MannequinOptions o;
  o.rest_pose = true;
  o.target_vertices = target_vertices;
  return o;
}

TEST(Mannequin, RestPoseIsAClosedSurfaceWithNoBuriedSkin) {
  auto man = Mannequin::build(rest_options(8000));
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
  EXPECT_FLOAT_EQ(float(bounds_of(m).lo.z), 0.0f);
  // Every vertex is on the outer surface of the rest union (within the meshing error), none inside a part.
  for (std::size_t i = 0; i < m.vertex_count(); ++i)
    ASSERT_LT(std::abs(man->signed_distance_m(Vec3(m.positions_m[i]))), 0.5 * man->grid_spacing_m()) << i;
  EXPECT_EQ(buried_area_fraction(*man), 0.0);
  // The arms stand clear of the trunk: the hands are well outside the thighs.
  EXPECT_GT(zone_centroid(m, "palms", true).x, 0.35);
}

TEST(Mannequin, IdentityTransformsReproduceTheRestPoseExactly) {
  auto man = Mannequin::build(rest_options(kCoarse));
  ASSERT_TRUE(man) << man.message();
  const std::vector<RigidTransform> identity(man->bone_transforms().size());
  ASSERT_GE(identity.size(), 13u);
  EXPECT_TRUE(skin_positions(man->rest_mesh().positions_m, man->skin_weights(), identity) == man->rest_mesh().positions_m);
  EXPECT_TRUE(man->mesh().positions_m == man->rest_mesh().positions_m);
  // Weights: at most four bones a vertex, non-negative, summing to one.
  const SkinWeights& w = man->skin_weights();
  ASSERT_EQ(w.vertex_count(), man->mesh().vertex_count());
  std::size_t blended = 0;
  for (std::size_t i = 0; i < w.vertex_count(); ++i) {
    double sum = 0;
    for (int k = 0; k < SkinWeights::kInfluences; ++k) {
      ASSERT_GE(w.weight[i][k], 0.0f);
      ASSERT_LT(w.bone[i][k], identity.size());
      sum += w.weight[i][k];
    }
    ASSERT_NEAR(sum, 1.0, 1e-6) << i;
    blended += w.weight[i][0] < 0.99f && w.weight[i][1] < 0.99f && w.weight[i][2] < 0.99f && w.weight[i][3] < 0.99f;
  }
  // Joints blend, limb segments move rigidly: a minority of the skin, but some, has several bones.
  EXPECT_GT(blended, w.vertex_count() / 20);
  EXPECT_LT(blended, w.vertex_count() / 2);
}

TEST(Mannequin, PosedMeshIsTheRestMeshSkinnedByTheBoneTransforms) {
  const Mannequin man = build(Posture::kneeling, kCoarse);
  const auto skinned = skin_positions(man.rest_mesh().positions_m, man.skin_weights(), man.bone_transforms());
  ASSERT_EQ(skinned.size(), man.mesh().vertex_count());
  for (std::size_t i = 0; i < skinned.size(); ++i)
    ASSERT_LT(length(Vec3(skinned[i]) - Vec3(man.mesh().positions_m[i])), 1e-5) << i;
}

// ---------------------------------------------------------------------------------------------
// Posture-specific geometry.

TEST(Mannequin, StandingFacesPlusYWithHeadOnTop) {
  auto m = make_mannequin({});
  ASSERT_TRUE(m);
  const Bounds b = bounds_of(*m);
  EXPECT_NEAR(b.hi.z, 1.75, 0.02);
  EXPECT_GT(zone_centroid(*m, "nose").y, zone_centroid(*m, "head_back").y);
  EXPECT_GT(zone_centroid(*m, "chest").y, zone_centroid(*m, "upper_back").y);
  EXPECT_GT(zone_centroid(*m, "head_top").z, 1.65);
  EXPECT_LT(zone_centroid(*m, "feet").z, 0.1);
  // Palms face the thighs: the palm centroid is nearer the midline than the back of the hand, and the
  // hands hang beside the thighs (not abducted as in the rest pose).
  EXPECT_LT(zone_centroid(*m, "palms", true).x, zone_centroid(*m, "hands_back", true).x - 0.01);
  EXPECT_LT(zone_centroid(*m, "palms", true).x, 0.3);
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
  EXPECT_NEAR(zone_min_z(*m, "buttocks"), 0.45, 0.02);
  EXPECT_LT(zone_centroid(*m, "feet").z, 0.1);  // feet reach the floor
  // Thighs roughly horizontal, ahead of the trunk.
  EXPECT_GT(zone_centroid(*m, "thighs").y, zone_centroid(*m, "buttocks").y + 0.15);
}

TEST(Mannequin, BendingFlexesTheTrunkAsAsked) {
  for (double flexion_deg : {60.0, 90.0}) {
    MannequinOptions o;
    o.posture = Posture::bending;
    o.trunk_flexion_deg = flexion_deg;
    o.target_vertices = 4000;
    auto m = make_mannequin(o);
    ASSERT_TRUE(m);
    // The back's axis, from the lower back to the upper back, tilts from the vertical by the trunk
    // flexion (the lower back's centroid sits on the pelvis, which tilts by a third of it: allow 15 deg).
    const Vec3 axis = zone_centroid(*m, "upper_back") - zone_centroid(*m, "lower_back");
    const double tilt_deg = std::atan2(axis.y, axis.z) * 180 / kPi;
    EXPECT_NEAR(tilt_deg, flexion_deg, 15.0) << flexion_deg;
    EXPECT_LT(zone_min_z(*m, "feet"), 0.01);
  }
}

TEST(Mannequin, KneelingRestsOnKneesAndShinsWithThighsUpright) {
  MannequinOptions o;
  o.posture = Posture::kneeling;
  o.target_vertices = 4000;
  auto m = make_mannequin(o);
  ASSERT_TRUE(m);
  EXPECT_LT(zone_min_z(*m, "lower_legs"), 0.02);
  EXPECT_GT(zone_centroid(*m, "thighs").z, zone_centroid(*m, "lower_legs").z + 0.2);
  EXPECT_LT(zone_centroid(*m, "lower_legs").z, 0.12);
  EXPECT_NEAR(bounds_of(*m).hi.z, 1.75 - 0.415 - 0.075 + 0.05, 0.08);  // shin and foot height fold away
}

TEST(Mannequin, ArmsRaisedLiftsTheHandsAboveTheHead) {
  MannequinOptions o;
  o.posture = Posture::arms_raised;
  o.target_vertices = 4000;
  auto m = make_mannequin(o);
  ASSERT_TRUE(m);
  EXPECT_GT(zone_centroid(*m, "hands_back").z, zone_centroid(*m, "head_top").z + 0.2);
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
  EXPECT_EQ(parse_posture("bending_forward").value(), Posture::bending);
  EXPECT_EQ(parse_posture("standing_arms_raised").value(), Posture::arms_raised);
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
