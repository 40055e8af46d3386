// The Vernez et al. 2015 comparison (cli/vernez_comparison.hpp): which zones make each site, where
// each site's dosimeter sits and what skin its badge holds (on small synthetic meshes), which
// posture stands for each column, the published table's shape and its duplicated row, and how a
// site's reading and a column's mean absolute difference are formed (not uvdose's numbers).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <tuple>

#include "cli/vernez_comparison.hpp"
#include "engine/geometry/body_zones.hpp"
#include "engine/geometry/makehuman_assets.hpp"
#include "engine/geometry/makehuman_body.hpp"

namespace uvdose::cli::vernez {
namespace {

std::set<std::string> zones_of(std::string_view site) {
  for (const auto& s : sites())
    if (s.name == site) return {s.zones.begin(), s.zones.end()};
  ADD_FAILURE() << "no site " << site;
  return {};
}

TEST(VernezComparison, EachSiteIsTheZonesDocsBodyMdNames) {
  ASSERT_EQ(sites().size(), 13u);
  const std::map<std::string, std::set<std::string>> expected = {
      {"Face", {"forehead", "eyes", "nose", "cheek_left", "cheek_right", "lips", "chin"}},
      {"Skull", {"skull_top", "head_back"}},
      {"Forearm", {"forearm_outer_left", "forearm_outer_right"}},
      {"Upper arm", {"upper_arm_outer_left", "upper_arm_outer_right"}},
      {"Neck", {"neck_back"}},
      {"Top of shoulders", {"shoulder_top_left", "shoulder_top_right"}},
      {"Belly", {"belly"}},
      {"Upper back", {"upper_back"}},
      {"Hand", {"hand_back_left", "hand_back_right"}},
      {"Shoulder", {"shoulder_left", "shoulder_right"}},
      {"Upper leg", {"thigh_front_left", "thigh_front_right", "knee_left", "knee_right"}},
      {"Lower leg", {"lower_leg_back_left", "lower_leg_back_right"}},
      {"Lower back", {"lower_back"}},
  };
  for (const auto& [site, zones] : expected) EXPECT_EQ(zones_of(site), zones) << site;
  // Every zone is one of the MakeHuman body's, and no zone serves two sites.
  const auto names = geometry::body_zone_names();
  const std::set<std::string> body(names.begin(), names.end());
  std::set<std::string> used;
  for (const auto& s : sites())
    for (auto z : s.zones) {
      EXPECT_TRUE(body.contains(std::string(z))) << s.name << ": " << z;
      EXPECT_TRUE(used.insert(std::string(z)).second) << z << " in two sites";
    }
}

TEST(VernezComparison, EachColumnIsAShippedPostureOnItsSupport) {
  const auto columns = default_columns();
  ASSERT_EQ(columns.size(), 5u);
  const std::vector<std::tuple<std::string, std::string, std::string>> expected = {
      {"Seated", "sitting", "bench"},
      {"Kneeling", "kneeling_gardening", "none"},
      {"Standing erect arms down", "standing", "none"},
      {"Standing erect arms up", "standing_arms_raised", "none"},
      {"Standing bowing", "bending_forward", "none"}};
  for (std::size_t c = 0; c < columns.size(); ++c) {
    EXPECT_EQ(std::string(columns[c].name), std::get<0>(expected[c]));
    EXPECT_EQ(columns[c].posture, std::get<1>(expected[c]));
    EXPECT_EQ(columns[c].support, std::get<2>(expected[c]));
    EXPECT_TRUE(geometry::assets::posture_file(columns[c].posture)) << columns[c].posture;
    EXPECT_FALSE(columns[c].why.empty());
  }
}

TEST(VernezComparison, ThePublishedTableKeepsItsDuplicatedRowMarked) {
  std::size_t top = 99, back = 99;
  for (std::size_t s = 0; s < sites().size(); ++s) {
    if (sites()[s].name == "Top of shoulders") top = s;
    if (sites()[s].name == "Upper back") back = s;
    EXPECT_EQ(is_duplicated_row(s), sites()[s].name == "Top of shoulders");
    for (std::size_t c = 0; c < 5; ++c) {
      EXPECT_GT(published_pct(s, c), 0);
      EXPECT_LT(published_pct(s, c), 100);
    }
  }
  for (std::size_t c = 0; c < 5; ++c) EXPECT_EQ(published_pct(top, c), published_pct(back, c));
}

// Zone sums where every zone has area 1 m2 and F_sky `f`, except those in `over`.
ZoneSums uniform(double f, const std::map<std::string, std::pair<double, double>>& over = {}) {
  ZoneSums z;
  for (const auto& name : geometry::body_zone_names()) z[name] = {1.0, f};
  for (const auto& [name, af] : over) z[name] = {af.first, af.first * af.second};
  return z;
}

TEST(VernezComparison, ASiteIsTheAreaWeightedMeanOfItsZonesAndAMissingZoneIsNamed) {
  const auto& skull = sites()[1];
  ASSERT_EQ(skull.name, "Skull");
  auto f = site_mean(skull, uniform(0.5, {{"skull_top", {3.0, 0.9}}, {"head_back", {1.0, 0.1}}}));
  ASSERT_TRUE(f) << f.message();
  EXPECT_DOUBLE_EQ(*f, (3.0 * 0.9 + 1.0 * 0.1) / 4.0);
  ZoneSums missing = uniform(0.5);
  missing.erase("head_back");
  f = site_mean(skull, missing);
  ASSERT_FALSE(f);
  EXPECT_NE(f.message().find("head_back"), std::string::npos) << f.message();
  EXPECT_NE(f.message().find("Skull"), std::string::npos) << f.message();
}

TEST(VernezComparison, AColumnsMeanAbsoluteDifferenceIsOverItsSitesInPercent) {
  // Every site at F_sky 0.5: uvdose says 50 % everywhere.
  auto r = compare_column(2, uniform(0.5));
  ASSERT_TRUE(r) << r.message();
  double all = 0, without = 0;
  for (std::size_t s = 0; s < sites().size(); ++s) {
    EXPECT_DOUBLE_EQ(r->uvdose_pct[s], 50.0);
    EXPECT_DOUBLE_EQ(r->published_pct[s], published_pct(s, 2));
    all += std::abs(50.0 - published_pct(s, 2));
    if (!is_duplicated_row(s)) without += std::abs(50.0 - published_pct(s, 2));
  }
  EXPECT_DOUBLE_EQ(r->mad_all, all / 13);
  EXPECT_DOUBLE_EQ(r->mad_without_dup, without / 12);
  EXPECT_FALSE(compare_column(5, uniform(0.5)));
}

TEST(VernezComparison, AChoiceOnTheCommandLineReplacesAColumnsPosture) {
  auto c = parse_choice("Seated=sitting:chair");
  ASSERT_TRUE(c) << c.message();
  EXPECT_EQ(c->first, 0u);
  EXPECT_EQ(c->second.posture, "sitting");
  EXPECT_EQ(c->second.support, "chair");
  c = parse_choice("Kneeling=kneeling");
  ASSERT_TRUE(c) << c.message();
  EXPECT_EQ(c->first, 1u);
  EXPECT_EQ(c->second.support, "none");
  auto bad = parse_choice("Lying=lying_supine");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.message().find("Standing bowing"), std::string::npos) << bad.message();
  EXPECT_FALSE(parse_choice("Seated=sitting:sofa"));
  EXPECT_FALSE(parse_choice("Seated"));
}

// --- dosimeters ---

// A mesh of loose vertices (no triangles: the rules read positions, normals, areas and zones only).
struct PointMesh {
  geometry::Mesh mesh;
  explicit PointMesh(std::vector<std::string> zones) { mesh.zone_names = std::move(zones); }
  std::uint32_t add(geometry::Vec3f p, std::uint16_t zone, geometry::Vec3f n = {0, 0, 1}, double area_m2 = 1e-4) {
    mesh.positions_m.push_back(p), mesh.normals.push_back(n), mesh.vertex_area_m2.push_back(area_m2);
    mesh.vertex_zone.push_back(zone);
    return static_cast<std::uint32_t>(mesh.vertex_count() - 1);
  }
};

TEST(VernezDosimeters, EachSiteHasTheRuleDocsBodyMdNamesInOneOfItsZones) {
  ASSERT_EQ(placements().size(), sites().size());
  using R = Landmark;
  const std::map<std::string, std::tuple<std::set<std::string>, Landmark, bool>> expected = {
      {"Face", {{"forehead"}, R::centre, true}},
      {"Skull", {{"skull_top"}, R::highest, true}},
      {"Forearm", {{"forearm_outer_left", "forearm_outer_right"}, R::centre, false}},
      {"Upper arm", {{"upper_arm_outer_left", "upper_arm_outer_right"}, R::centre, false}},
      {"Neck", {{"neck_back"}, R::lowest, true}},
      {"Top of shoulders", {{"shoulder_top_left", "shoulder_top_right"}, R::centre, false}},
      {"Belly", {{"belly"}, R::centre, true}},
      {"Upper back", {{"upper_back"}, R::centre, true}},
      {"Hand", {{"hand_back_left", "hand_back_right"}, R::centre, false}},
      {"Shoulder", {{"shoulder_left", "shoulder_right"}, R::highest, false}},
      {"Upper leg", {{"thigh_front_left", "thigh_front_right"}, R::centre, false}},
      {"Lower leg", {{"lower_leg_back_left", "lower_leg_back_right"}, R::centre, false}},
      {"Lower back", {{"lower_back"}, R::centre, true}},
  };
  for (std::size_t s = 0; s < sites().size(); ++s) {
    const auto& p = placements()[s];
    EXPECT_EQ(p.site, sites()[s].name);
    const auto& [zones, rule, midline] = expected.at(std::string(p.site));
    EXPECT_EQ(std::set<std::string>(p.zones.begin(), p.zones.end()), zones) << p.site;
    EXPECT_EQ(p.landmark, rule) << p.site;
    EXPECT_EQ(p.midline, midline) << p.site;
    EXPECT_FALSE(p.where.empty() || p.why.empty()) << p.site;
    // A dosimeter is worn on its site: its zone is one of the site's zones.
    for (auto z : p.zones)
      EXPECT_NE(std::find(sites()[s].zones.begin(), sites()[s].zones.end(), z), sites()[s].zones.end()) << p.site << " " << z;
  }
}

TEST(VernezDosimeters, TheLandmarkRulesPickTheVertexTheySay) {
  PointMesh m({"other", "forehead"});
  m.add({0, 0, 9}, 0);                                          // higher, but not the zone's
  const auto off_high = m.add({0.05f, 0, 1.70f}, 1);            // the zone's highest, 5 cm off the midline
  const auto mid_high = m.add({0.004f, 0, 1.65f}, 1);           // highest within 1 cm of x = 0
  const auto mid_low = m.add({-0.008f, 0, 1.55f}, 1);           // lowest on the midline
  const auto off_low = m.add({-0.03f, 0, 1.50f}, 1);            // the zone's lowest
  const auto mid_centre = m.add({0, 0.01f, 1.60f}, 1, {0, 1, 0}, 8e-4);  // carries most of the area
  auto pick = [&](Landmark rule, bool midline) {
    auto v = landmark_vertex(m.mesh, "forehead", rule, midline);
    EXPECT_TRUE(v) << v.message();
    return v ? *v : 999u;
  };
  EXPECT_EQ(pick(Landmark::highest, false), off_high);
  EXPECT_EQ(pick(Landmark::highest, true), mid_high);
  EXPECT_EQ(pick(Landmark::lowest, false), off_low);
  EXPECT_EQ(pick(Landmark::lowest, true), mid_low);
  // The area-weighted centroid (0.0013, 0.0067, 1.600 m) is nearest the heavy vertex; moving the
  // weight onto the off-midline high vertex moves the centroid to (0.048, 0, 1.695 m): the centre
  // is that vertex, or on the midline the candidate nearest it.
  EXPECT_EQ(pick(Landmark::centre, false), mid_centre);
  EXPECT_EQ(pick(Landmark::centre, true), mid_centre);
  m.mesh.vertex_area_m2[mid_centre] = 1e-4, m.mesh.vertex_area_m2[off_high] = 1e-2;
  EXPECT_EQ(pick(Landmark::centre, false), off_high);
  EXPECT_EQ(pick(Landmark::centre, true), mid_high);
  // A zone the body lacks, and a midline rule on a zone with no midline vertex, are named.
  auto missing = landmark_vertex(m.mesh, "chin", Landmark::centre, false);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.message().find("chin"), std::string::npos) << missing.message();
  PointMesh side({"shoulder_left"});
  side.add({-0.2f, 0, 1.4f}, 0);
  EXPECT_TRUE(landmark_vertex(side.mesh, "shoulder_left", Landmark::highest, false));
  auto off = landmark_vertex(side.mesh, "shoulder_left", Landmark::highest, true);
  ASSERT_FALSE(off);
  EXPECT_NE(off.message().find("midline"), std::string::npos) << off.message();
}

// A square grid of `half` x 2 + 1 points a side, `step_m` apart, in the plane z = z_m with
// normals `n`, two triangles per cell; returns the vertex at grid point (i, j).
std::map<std::pair<int, int>, std::uint32_t> add_grid(PointMesh& m, int half, float step_m, float z_m, geometry::Vec3f n) {
  std::map<std::pair<int, int>, std::uint32_t> at;
  for (int i = -half; i <= half; ++i)
    for (int j = -half; j <= half; ++j) at[{i, j}] = m.add({step_m * i, step_m * j, z_m}, 0, n);
  for (int i = -half; i < half; ++i)
    for (int j = -half; j < half; ++j) {
      m.mesh.triangles.push_back({at[{i, j}], at[{i + 1, j}], at[{i + 1, j + 1}]});
      m.mesh.triangles.push_back({at[{i, j}], at[{i + 1, j + 1}], at[{i, j + 1}]});
    }
  return at;
}

TEST(VernezDosimeters, ABadgeIsTheSkinWithinItsRadiusOnTheLandmarksSide) {
  // A slab 1 cm thick: a grid of 1 cm cells on its top face (normals up) and one under it (down).
  PointMesh m({"hand_back_right"});
  auto top = add_grid(m, 5, 0.01f, 1.0f, {0, 0, 1});
  auto bottom = add_grid(m, 5, 0.01f, 0.99f, {0, 0, -1});
  const double radius_m = 0.025, disc_m2 = std::numbers::pi * radius_m * radius_m;
  const Badge badge = badge_of(m.mesh, top[{0, 0}], radius_m);
  // The disc's area (to the sampling's 1.25 mm), on the top face only though the bottom is 1 cm away.
  EXPECT_NEAR(badge.area_m2, disc_m2, 0.02 * disc_m2);
  std::set<std::uint32_t> bottom_vertices;
  for (const auto& [ij, v] : bottom) bottom_vertices.insert(v);
  for (std::size_t k = 0; k < badge.vertices.size(); ++k) {
    EXPECT_FALSE(bottom_vertices.contains(badge.vertices[k]));
    // No vertex farther than the radius plus a cell's diagonal carries any of it.
    const geometry::Vec3 p(m.mesh.positions_m[badge.vertices[k]]);
    EXPECT_LE(std::hypot(p.x, p.y), radius_m + 0.0142);
    EXPECT_GT(badge.weight_m2[k], 0);
  }
  EXPECT_TRUE(std::is_sorted(badge.vertices.begin(), badge.vertices.end()));
  // Read through the badge, a field linear over the plane is its value at the centre (the disc is
  // symmetric about it) and a constant is itself.
  std::vector<double> x(m.mesh.vertex_count()), one(m.mesh.vertex_count(), 0.7);
  for (std::size_t v = 0; v < x.size(); ++v) x[v] = 0.3 + 2.0 * m.mesh.positions_m[v][0] - m.mesh.positions_m[v][1];
  Dosimeter d;
  d.badge = badge;
  EXPECT_NEAR(dosimeter_reading(d, x), 0.3, 1e-3);
  EXPECT_NEAR(dosimeter_reading(d, one), 0.7, 1e-12);
  // A tilted landmark normal still takes its own face: only the sign of n . n_landmark counts.
  m.mesh.normals[top[{0, 0}]] = {0.6f, 0, 0.8f};
  EXPECT_EQ(badge_of(m.mesh, top[{0, 0}], radius_m).vertices, badge.vertices);
  // At a corner of the slab, a quarter of the disc is on it.
  const Badge corner = badge_of(m.mesh, bottom[{5, 5}], radius_m);
  EXPECT_NEAR(corner.area_m2, disc_m2 / 4, 0.04 * disc_m2 / 4);
  for (const auto v : corner.vertices) EXPECT_TRUE(bottom_vertices.contains(v));
}

// A synthetic body with every zone of the MakeHuman body: one horizontal triangle each, with a
// vertex on the midline, at a height of its own, so that every placement finds its landmark.
geometry::Mesh every_zone_body() {
  const auto names = geometry::body_zone_names();
  PointMesh m(std::vector<std::string>(names.begin(), names.end()));
  for (std::size_t z = 0; z < names.size(); ++z) {
    const float height_m = 0.1f + 0.1f * float(z);
    const auto zone = static_cast<std::uint16_t>(z);
    const auto a = m.add({-0.05f, 0, height_m}, zone), b = m.add({0.05f, 0, height_m}, zone),
               c = m.add({0, 0.05f, height_m}, zone);
    m.mesh.triangles.push_back({a, b, c});
  }
  return m.mesh;
}

TEST(VernezDosimeters, EverySiteIsReadAsTheMeanOfItsDosimetersAreaWeightedOverEachBadge) {
  const geometry::Mesh body = every_zone_body();
  auto placed = place_dosimeters(body, 0.01);
  ASSERT_TRUE(placed) << placed.message();
  std::size_t paired = 0;
  for (const auto& p : placements()) paired += p.zones.size() == 2;
  EXPECT_EQ(paired, 7u);
  ASSERT_EQ(placed->size(), sites().size() + paired);
  for (const auto& d : *placed) {
    EXPECT_EQ(body.zone_names[body.vertex_zone[d.landmark]], d.zone);
    EXPECT_GT(d.badge.area_m2, 0) << d.zone;
    // The badge is its zone's triangle's (the zones are 10 cm apart).
    for (const auto v : d.badge.vertices) EXPECT_EQ(body.vertex_zone[v], body.vertex_zone[d.landmark]) << d.zone;
    if (placements()[d.site].midline) {
      EXPECT_EQ(body.positions_m[d.landmark][0], 0.0f) << d.zone;
    }
  }
  // Left zones read 0.2, the others 0.6.
  std::vector<double> measure(body.vertex_count(), 0.0);
  for (std::size_t v = 0; v < body.vertex_count(); ++v)
    measure[v] = body.zone_names[body.vertex_zone[v]].ends_with("_left") ? 0.2 : 0.6;
  // One dosimeter's reading: rest-pose areas weight its badge's vertices.
  Dosimeter d;
  d.site = 0, d.badge.vertices = {0, 2}, d.badge.weight_m2 = {1e-4, 3e-4}, d.badge.area_m2 = 4e-4;
  std::vector<double> two(body.vertex_count(), 0.0);
  two[0] = 0.2, two[2] = 0.6;
  EXPECT_DOUBLE_EQ(dosimeter_reading(d, two), (0.2 + 3 * 0.6) / 4);
  // A site's reading: the mean of its dosimeters (a paired site's two sides count alike).
  auto sites_read = site_readings(*placed, measure);
  ASSERT_TRUE(sites_read) << sites_read.message();
  for (std::size_t s = 0; s < sites().size(); ++s)
    EXPECT_DOUBLE_EQ((*sites_read)[s], placements()[s].zones.size() == 2 ? 0.4 : 0.6) << sites()[s].name;
  auto r = compare_values(0, *sites_read);
  ASSERT_TRUE(r) << r.message();
  EXPECT_DOUBLE_EQ(r->uvdose_pct[2], 40.0);  // Forearm, paired
  EXPECT_DOUBLE_EQ(r->uvdose_pct[0], 60.0);  // Face
  // A site left without a dosimeter, a short list of values and a bad radius are refused.
  auto fewer = *placed;
  fewer.erase(std::remove_if(fewer.begin(), fewer.end(), [](const Dosimeter& x) { return x.site == 4; }), fewer.end());
  auto no_neck = site_readings(fewer, measure);
  ASSERT_FALSE(no_neck);
  EXPECT_NE(no_neck.message().find("Neck"), std::string::npos) << no_neck.message();
  EXPECT_FALSE(compare_values(0, std::vector<double>(12, 0.5)));
  EXPECT_FALSE(place_dosimeters(body, 0.0));
}

// The rules on the MakeHuman rest body itself (no ray tracing): each landmark lies where its rule
// and its name say.
TEST(VernezDosimeters, OnTheMakeHumanRestBodyEachLandmarkLiesWhereItsNameSays) {
  geometry::MakeHumanOptions o;
  o.rest_pose = true;
  auto body = geometry::build_makehuman_body(o);
  ASSERT_TRUE(body) << body.message();
  const auto& m = body->mesh;
  auto placed = place_dosimeters(m, kBadgeRadius_m);
  ASSERT_TRUE(placed) << placed.message();
  const double disc_m2 = std::numbers::pi * kBadgeRadius_m * kBadgeRadius_m;
  std::map<std::string, geometry::Vec3> at;
  for (const auto& d : *placed) {
    at[d.zone] = geometry::Vec3(m.positions_m[d.landmark]);
    // Every badge lies on the skin around its landmark: near the disc's 19.6 cm2 (more on a
    // concave or folded patch, less where the skin turns away) and over several vertices.
    EXPECT_GT(d.badge.area_m2, 0.7 * disc_m2) << d.zone;
    EXPECT_LT(d.badge.area_m2, 1.5 * disc_m2) << d.zone;
    EXPECT_GE(d.badge.vertices.size(), 4u) << d.zone;
  }
  // The highest and lowest rules against every vertex of their zone.
  auto zone_z = [&](const std::string& zone, bool midline, bool highest) {
    double best = highest ? -1e9 : 1e9;
    for (std::size_t v = 0; v < m.vertex_count(); ++v)
      if (m.zone_names[m.vertex_zone[v]] == zone && (!midline || std::abs(m.positions_m[v][0]) <= kMidlineTolerance_m))
        best = highest ? std::max<double>(best, m.positions_m[v][2]) : std::min<double>(best, m.positions_m[v][2]);
    return best;
  };
  EXPECT_DOUBLE_EQ(at["skull_top"].z, zone_z("skull_top", true, true));
  EXPECT_DOUBLE_EQ(at["neck_back"].z, zone_z("neck_back", true, false));
  EXPECT_DOUBLE_EQ(at["shoulder_left"].z, zone_z("shoulder_left", false, true));
  // Where the names say: the face's badge above the eyes (1.545 m) and in front, the nape's below
  // the mouth's height and behind, the shoulders' tops out at the sides and high, the thighs' on
  // the front between crotch (0.772 m) and knee (0.447 m), the calves' behind; right is +x.
  EXPECT_GT(at["forehead"].z, 1.565);
  EXPECT_LT(at["neck_back"].z, 1.463);
  EXPECT_LT(at["neck_back"].y, at["forehead"].y - 0.12);
  for (const char* side : {"left", "right"}) {
    const double sign = std::string(side) == "right" ? 1 : -1;
    const auto zone = [&](const char* base) { return at.at(std::string(base) + "_" + side); };
    EXPECT_GT(sign * zone("shoulder").x, 0.12) << side;
    EXPECT_GT(zone("shoulder").z, 1.30) << side;
    EXPECT_GT(zone("thigh_front").z, 0.447) << side;
    EXPECT_LT(zone("thigh_front").z, 0.772) << side;
    EXPECT_GT(zone("thigh_front").y, zone("lower_leg_back").y) << side;
    EXPECT_GT(sign * zone("hand_back").x, sign * zone("forearm_outer").x) << side;
  }
  EXPECT_GT(at["upper_back"].z, at["lower_back"].z);
  EXPECT_LT(at["upper_back"].y, at["belly"].y - 0.15);
  EXPECT_LT(at["lower_back"].y, at["belly"].y - 0.15);
}

}  // namespace
}  // namespace uvdose::cli::vernez
