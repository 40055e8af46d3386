// Occluders: the Occluder value type (kind names, world-fixed rule), the head found from zones or
// from the top of a bare mesh, and the meshes of hats, parasol, wall and mesh files against the
// dimensions occluders.cpp documents, measured on the generated vertices.
#include <gtest/gtest.h>

#include <stdlib.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>

#include "engine/geometry/mannequin.hpp"
#include "engine/geometry/mesh_io.hpp"
#include "engine/geometry/mesh_ops.hpp"
#include "engine/visibility/occluder.hpp"
#include "engine/visibility/occluders.hpp"
#include "tests/engine/geometry/test_meshes.hpp"

namespace uvdose::visibility {
namespace {

namespace fs = std::filesystem;
namespace gt = geometry::testing;
using geometry::Mesh;
using geometry::Vec3;
using Kind = Occluder::Kind;
constexpr double kPi = std::numbers::pi;
constexpr double kFloat = 2e-6;  // positions are float: a few ulps at metre scale

// ---------------------------------------------------------------------------------------------
// The value type.

TEST(OccluderKind, NamesRoundTripThroughParse) {
  const std::pair<Kind, const char*> names[] = {{Kind::cap, "cap"},
                                                {Kind::wide_brim_hat, "wide_brim_hat"},
                                                {Kind::parasol, "parasol"},
                                                {Kind::wall, "wall"},
                                                {Kind::mesh_file, "mesh_file"}};
  for (auto [kind, name] : names) {
    EXPECT_EQ(to_string(kind), name);
    const auto back = parse_occluder_kind(name);
    ASSERT_TRUE(back.has_value()) << name;
    EXPECT_EQ(*back, kind) << name;
  }
  EXPECT_EQ(to_string(static_cast<Kind>(99)), "unknown");
}

TEST(OccluderKind, ParseRefusesAnythingButTheExactNames) {
  for (const char* bad : {"", "hat", "Cap", "cap ", " wall", "wide-brim-hat", "unknown", "mesh"})
    EXPECT_FALSE(parse_occluder_kind(bad).has_value()) << '"' << bad << '"';
}

TEST(OccluderKind, HatsMoveWithTheBodyEverythingElseStaysInTheWorld) {
  EXPECT_FALSE(is_world_fixed(Kind::cap));
  EXPECT_FALSE(is_world_fixed(Kind::wide_brim_hat));
  EXPECT_TRUE(is_world_fixed(Kind::parasol));
  EXPECT_TRUE(is_world_fixed(Kind::wall));
  EXPECT_TRUE(is_world_fixed(Kind::mesh_file));
  Occluder o;
  o.kind = Kind::wall;
  EXPECT_TRUE(is_world_fixed(o));
  o.kind = Kind::wide_brim_hat;
  EXPECT_FALSE(is_world_fixed(o));
}

// ---------------------------------------------------------------------------------------------
// find_head.

// A head of radius r at `c`: an icosphere labelled head_top above 0.6 r, nose beyond 0.7 r along
// `nose_axis` (0: +x, 1: +y), cheeks elsewhere; on a 'chest' cube below it that must be ignored.
// The icosphere is mirror-symmetric in x, y and z, so each zone's centroid lies on its axis.
Mesh zoned_head(Vec3 c, double r, int nose_axis) {
  Mesh head = gt::icosphere(3, r, c);
  head.zone_names = {"head_top", "nose", "cheeks"};
  for (std::size_t i = 0; i < head.vertex_count(); ++i) {
    const Vec3 d = Vec3(head.positions_m[i]) - c;
    head.vertex_zone[i] = d.z > 0.6 * r ? 0 : (nose_axis == 0 ? d.x : d.y) > 0.7 * r ? 1 : 2;
  }
  Mesh body = gt::cube(0.4, 4, {c.x - 0.2, c.y - 0.2, c.z - r - 0.45});
  body.zone_names = {"chest"};
  geometry::append(body, head);
  return body;
}

TEST(FindHead, FromHeadZonesIgnoresTheRestOfTheBody) {
  const Vec3 c{0.2, -0.1, 1.6};
  const double r = 0.1;
  const HeadFrame h = find_head(zoned_head(c, r, 1));
  EXPECT_NEAR(h.centre.x, c.x, 1e-5);
  EXPECT_NEAR(h.centre.y, c.y, 1e-5);
  EXPECT_NEAR(h.centre.z, c.z, 1e-5);
  EXPECT_NEAR(h.up.z, 1.0, 1e-6);
  EXPECT_NEAR(h.forward.y, 1.0, 1e-6);
  EXPECT_NEAR(dot(h.up, h.forward), 0.0, 1e-9);
  EXPECT_NEAR(h.top_m, r, 1e-5);  // the pole vertex (0, 0, r) is on the sphere
  // 1.1 x the median distance from the vertical axis; on a sphere cos(polar) is uniform over the
  // area, so that median is r sin(60 deg). The icosphere's vertices are nearly uniform.
  EXPECT_NEAR(h.radius_m, 1.1 * r * std::sqrt(3.0) / 2, 0.02 * r);
}

TEST(FindHead, ForwardFollowsTheNoseZone) {
  const Vec3 c{0, 0, 1.6};
  const HeadFrame h = find_head(zoned_head(c, 0.1, 0));  // nose towards +x: the body faces east
  EXPECT_NEAR(h.forward.x, 1.0, 1e-6);
  EXPECT_NEAR(h.up.z, 1.0, 1e-6);
}

TEST(FindHead, WithoutHeadZonesTakesTheTopEighthUprightFacingPlusY) {
  // A bare sphere (zone "skin") 2r tall: the top eighth is the cap within 0.25 r of the top, whose
  // area is uniform in height: its area centroid is 0.875 r above the sphere's centre, its
  // median height too, where the distance from the axis is r sqrt(1 - 0.875^2).
  const Vec3 c{0.3, 0.4, 1.0};
  const double r = 0.5;
  const Mesh bare = gt::icosphere(4, r, c);
  ASSERT_EQ(bare.zone_names, std::vector<std::string>{"skin"});
  const HeadFrame h = find_head(bare);
  EXPECT_NEAR(h.centre.x, c.x, 1e-4);
  EXPECT_NEAR(h.centre.y, c.y, 1e-4);
  EXPECT_NEAR(h.centre.z, c.z + 0.875 * r, 0.01 * r);
  EXPECT_EQ(h.up.x, 0.0);
  EXPECT_EQ(h.up.y, 0.0);
  EXPECT_EQ(h.up.z, 1.0);
  EXPECT_NEAR(h.forward.y, 1.0, 1e-12);
  EXPECT_NEAR(h.top_m, c.z + r - h.centre.z, 1e-5);
  EXPECT_NEAR(h.radius_m, 1.1 * r * std::sqrt(1 - 0.875 * 0.875), 0.03 * r);
}

TEST(FindHead, EmptyMeshHasNoHead) {
  const HeadFrame h = find_head(Mesh{});
  EXPECT_EQ(h.radius_m, 0.0);
  Occluder cap;
  cap.kind = Kind::cap;
  auto m = occluder_mesh(cap, h);
  ASSERT_FALSE(m);
  EXPECT_NE(m.message().find("no head"), std::string::npos) << m.message();
}

TEST(FindHead, StandingMannequinHeadIsOnTopFacingPlusY) {
  geometry::MannequinOptions o;
  o.target_vertices = 2000;
  auto m = geometry::make_mannequin(o);
  ASSERT_TRUE(m) << m.message();
  const HeadFrame h = find_head(*m);
  EXPECT_NEAR(h.centre.x, 0.0, 0.02);
  EXPECT_GT(h.centre.z, 1.5);
  EXPECT_LT(h.centre.z, 1.75);
  EXPECT_NEAR(h.centre.z + h.top_m, geometry::bounds_of(*m).hi.z, 0.02);  // the crown is the top of the body
  EXPECT_GT(h.up.z, 0.95);
  EXPECT_GT(h.forward.y, 0.9);
  EXPECT_GT(h.radius_m, 0.06);  // an adult skull's half-width is 7-8 cm
  EXPECT_LT(h.radius_m, 0.13);
}

// ---------------------------------------------------------------------------------------------
// Hats, fitted to a head given by hand.

HeadFrame head_at(Vec3 centre, Vec3 forward = {0, 1, 0}) {
  HeadFrame h;
  h.centre = centre;
  h.up = {0, 0, 1};
  h.forward = forward;
  h.radius_m = 0.09;
  h.top_m = 0.11;
  return h;
}

struct Extent {
  double max_forward = -1e9, min_forward = 1e9, max_side = 0, max_radial = 0, min_up = 1e9, max_up = -1e9;
};

Extent extent_of(const Mesh& m, const HeadFrame& h) {
  Extent e;
  const Vec3 right = cross(h.forward, h.up);
  for (const auto& p : m.positions_m) {
    const Vec3 d = Vec3(p) - h.centre;
    e.max_forward = std::max(e.max_forward, dot(d, h.forward));
    e.min_forward = std::min(e.min_forward, dot(d, h.forward));
    e.max_side = std::max(e.max_side, std::abs(dot(d, right)));
    e.max_radial = std::max(e.max_radial, length(d - h.up * dot(d, h.up)));
    e.min_up = std::min(e.min_up, dot(d, h.up));
    e.max_up = std::max(e.max_up, dot(d, h.up));
  }
  return e;
}

// The fitting rules of occluders.cpp: the crown is 1.12 x the head radius (its surface 0.1 mm
// further out, so that the apex ring does not collapse to a point), its rim at a quarter of the
// centre-to-crown height, its apex 15 mm above the crown; brims start at 1.12 x the head radius.
double crown_r(const HeadFrame& h) { return 1.12 * h.radius_m; }
double crown_surface_r(const HeadFrame& h) { return crown_r(h) + 1e-4; }
double rim_h(const HeadFrame& h) { return 0.25 * h.top_m; }
double apex_h(const HeadFrame& h) { return h.top_m + 0.015; }

TEST(HatMesh, WideBrimHatIsAFlatRingOfTheBrimWidthAroundTheCrown) {
  const HeadFrame h = head_at({1, 2, 1.6});
  Occluder o;
  o.kind = Kind::wide_brim_hat;
  o.brim_width_m = 0.1;
  auto m = occluder_mesh(o, h);
  ASSERT_TRUE(m) << m.message();
  EXPECT_EQ(m->zone_names, std::vector<std::string>{"wide_brim_hat"});
  const Extent e = extent_of(*m, h);
  EXPECT_NEAR(e.max_radial, crown_r(h) + 0.1, kFloat);
  EXPECT_NEAR(e.max_forward, crown_r(h) + 0.1, kFloat);   // symmetric all round
  EXPECT_NEAR(e.min_forward, -(crown_r(h) + 0.1), kFloat);
  EXPECT_NEAR(e.min_up, rim_h(h), kFloat);
  EXPECT_NEAR(e.max_up, apex_h(h), kFloat);
  // Everything outside the crown is the brim, flat at the rim height.
  for (const auto& p : m->positions_m) {
    const Vec3 d = Vec3(p) - h.centre;
    if (std::hypot(d.x, d.y) > crown_r(h) + 1e-3) {
      ASSERT_NEAR(d.z, rim_h(h), kFloat);
    }
  }
}

TEST(HatMesh, CapHasAVisorOnlyAtTheFront) {
  const HeadFrame h = head_at({-0.5, 0.3, 1.55});
  Occluder o;
  o.kind = Kind::cap;
  o.brim_width_m = 0.07;
  auto m = occluder_mesh(o, h);
  ASSERT_TRUE(m) << m.message();
  EXPECT_EQ(m->zone_names, std::vector<std::string>{"cap"});
  const Extent e = extent_of(*m, h);
  EXPECT_NEAR(e.max_forward, crown_r(h) + 0.07, kFloat);  // the visor's tip, straight ahead
  EXPECT_NEAR(e.min_forward, -crown_surface_r(h), kFloat);  // only the crown behind
  EXPECT_NEAR(e.max_side, crown_surface_r(h), kFloat);      // the visor does not widen the cap
  EXPECT_NEAR(e.min_up, rim_h(h) - 0.01, kFloat);         // the visor droops 1 cm at its tip
  EXPECT_NEAR(e.max_up, apex_h(h), kFloat);
}

TEST(HatMesh, ZeroBrimIsTheCrownAlone) {
  const HeadFrame h = head_at({0, 0, 1.6});
  for (Kind k : {Kind::cap, Kind::wide_brim_hat}) {
    Occluder o;
    o.kind = k;
    o.brim_width_m = 0;
    auto m = occluder_mesh(o, h);
    ASSERT_TRUE(m) << m.message();
    const Extent e = extent_of(*m, h);
    EXPECT_NEAR(e.max_radial, crown_surface_r(h), kFloat) << to_string(k);
    EXPECT_NEAR(e.min_up, rim_h(h), kFloat) << to_string(k);
  }
}

TEST(HatMesh, FollowsTheHeadsFacing) {
  const HeadFrame east = head_at({0, 0, 1.6}, {1, 0, 0});
  Occluder o;
  o.kind = Kind::cap;
  o.brim_width_m = 0.08;
  auto m = occluder_mesh(o, east);
  ASSERT_TRUE(m) << m.message();
  double max_x = -1e9, max_y = -1e9;
  for (const auto& p : m->positions_m) max_x = std::max(max_x, double(p[0])), max_y = std::max(max_y, double(p[1]));
  EXPECT_NEAR(max_x, crown_r(east) + 0.08, kFloat);
  EXPECT_NEAR(max_y, crown_surface_r(east), kFloat);
}

TEST(HatMesh, BrimOutsideZeroToOneMetreIsAnErrorNamingIt) {
  const HeadFrame h = head_at({0, 0, 1.6});
  for (double bad : {-0.01, 1.0, 2.5, std::numeric_limits<double>::quiet_NaN()}) {
    Occluder o;
    o.kind = Kind::wide_brim_hat;
    o.brim_width_m = bad;
    auto m = occluder_mesh(o, h);
    ASSERT_FALSE(m) << bad;
    EXPECT_NE(m.message().find("brim_width_m"), std::string::npos) << m.message();
  }
}

// ---------------------------------------------------------------------------------------------
// Parasol and wall: world frame, whatever the head.

double horizontal_distance(const geometry::Vec3f& p, Vec3 c) { return std::hypot(p[0] - c.x, p[1] - c.y); }

TEST(ParasolMesh, CanopyOfTheRadiusAtTheHeightOnAPoleAtTheBearing) {
  Occluder o;
  o.kind = Kind::parasol;
  o.radius_m = 1.2;
  o.height_m = 2.1;
  o.distance_m = 2.0;
  const double rise = 0.15 * o.radius_m;  // the shallow cone of occluders.cpp
  for (double bearing : {0.0, 90.0, 180.0, 235.0}) {
    SCOPED_TRACE(bearing);
    o.bearing_deg = bearing;
    auto m = occluder_mesh(o, HeadFrame{});
    ASSERT_TRUE(m) << m.message();
    EXPECT_EQ(m->zone_names, std::vector<std::string>{"parasol"});
    const double b = bearing * kPi / 180;
    const Vec3 c{2.0 * std::sin(b), 2.0 * std::cos(b), 0};
    double max_r = 0, min_z = 1e9, max_z = -1e9;
    for (const auto& p : m->positions_m) {
      const double r = horizontal_distance(p, c);
      max_r = std::max(max_r, r);
      min_z = std::min(min_z, double(p[2]));
      max_z = std::max(max_z, double(p[2]));
      if (r > 0.05) {  // off the pole: on the cone from the apex down to the rim at height_m
        ASSERT_NEAR(p[2], o.height_m + rise * (1 - r / o.radius_m), 1e-4);
      } else {
        ASSERT_LE(r, 0.02 + 1e-4);  // the pole is 2 cm in radius
      }
    }
    EXPECT_NEAR(max_r, o.radius_m, 2e-4);
    EXPECT_NEAR(min_z, 0.0, kFloat);  // the pole stands on the ground
    EXPECT_NEAR(max_z, o.height_m + rise, kFloat);
  }
}

TEST(ParasolMesh, DoesNotDependOnTheHead) {
  Occluder o;
  o.kind = Kind::parasol;
  o.distance_m = 0;  // straight over the body is allowed
  auto a = occluder_mesh(o, HeadFrame{});
  auto b = occluder_mesh(o, head_at({3, 3, 1.2}, {1, 0, 0}));
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->positions_m, b->positions_m);
}

TEST(ParasolMesh, BadDimensionsAreErrors) {
  for (auto set : {+[](Occluder& o) { o.radius_m = 0; }, +[](Occluder& o) { o.height_m = -1; },
                   +[](Occluder& o) { o.distance_m = -0.5; }}) {
    Occluder o;
    o.kind = Kind::parasol;
    set(o);
    auto m = occluder_mesh(o, HeadFrame{});
    ASSERT_FALSE(m);
    EXPECT_NE(m.message().find("parasol"), std::string::npos) << m.message();
  }
}

TEST(WallMesh, UprightRectangleOfTheWidthAndHeightAtTheDistanceAndBearing) {
  Occluder o;
  o.kind = Kind::wall;
  o.width_m = 4.0;
  o.height_m = 2.5;
  o.distance_m = 3.0;
  for (double bearing : {0.0, 45.0, 90.0, 200.0}) {
    SCOPED_TRACE(bearing);
    o.bearing_deg = bearing;
    auto m = occluder_mesh(o, HeadFrame{});
    ASSERT_TRUE(m) << m.message();
    EXPECT_EQ(m->zone_names, std::vector<std::string>{"wall"});
    const double b = bearing * kPi / 180;
    const Vec3 toward{std::sin(b), std::cos(b), 0}, along{std::cos(b), -std::sin(b), 0};
    double lo_along = 1e9, hi_along = -1e9, lo_z = 1e9, hi_z = -1e9;
    for (std::size_t i = 0; i < m->vertex_count(); ++i) {
      const Vec3 p(m->positions_m[i]);
      ASSERT_NEAR(dot(p, toward), o.distance_m, 4 * kFloat);  // in the plane facing the body
      ASSERT_NEAR(std::abs(dot(Vec3(m->normals[i]), toward)), 1.0, 1e-6);
      lo_along = std::min(lo_along, dot(p, along)), hi_along = std::max(hi_along, dot(p, along));
      lo_z = std::min(lo_z, p.z), hi_z = std::max(hi_z, p.z);
    }
    EXPECT_NEAR(lo_along, -2.0, 4 * kFloat);
    EXPECT_NEAR(hi_along, 2.0, 4 * kFloat);
    EXPECT_NEAR(lo_z, 0.0, kFloat);
    EXPECT_NEAR(hi_z, 2.5, kFloat);
    EXPECT_NEAR(geometry::total_area_m2(*m), 4.0 * 2.5, 1e-5);
  }
}

TEST(WallMesh, BearingZeroIsNorthOfTheBody) {
  Occluder o;
  o.kind = Kind::wall;
  o.distance_m = 1.5;
  auto m = occluder_mesh(o, HeadFrame{});
  ASSERT_TRUE(m);
  for (const auto& p : m->positions_m) ASSERT_NEAR(p[1], 1.5, kFloat);
}

TEST(WallMesh, BadDimensionsAreErrors) {
  for (auto set : {+[](Occluder& o) { o.width_m = 0; }, +[](Occluder& o) { o.height_m = -2; },
                   +[](Occluder& o) { o.distance_m = 0; }}) {
    Occluder o;
    o.kind = Kind::wall;
    set(o);
    auto m = occluder_mesh(o, HeadFrame{});
    ASSERT_FALSE(m);
    EXPECT_NE(m.message().find("wall"), std::string::npos) << m.message();
  }
}

// ---------------------------------------------------------------------------------------------
// Mesh files.

TEST(MeshFileOccluder, LoadsTheFileInWorldCoordinates) {
  char name[] = "/tmp/uvdose_occluders_XXXXXX";
  ASSERT_NE(::mkdtemp(name), nullptr);
  const fs::path dir = name;
  const Mesh shed = gt::cube(1.0, 2, {2, -1, 0});
  const std::string path = (dir / "shed.ply").string();
  ASSERT_TRUE(geometry::write_ply(shed, path));
  Occluder o;
  o.kind = Kind::mesh_file;
  o.mesh_path = path;
  auto m = occluder_mesh(o, head_at({0, 0, 1.6}));
  fs::remove_all(dir);
  ASSERT_TRUE(m) << m.message();
  ASSERT_EQ(m->vertex_count(), shed.vertex_count());
  // World bounds: the shed lies farther from the origin than its size, so it comes recentred.
  const auto local = geometry::bounds_of(*m);
  const geometry::Vec3 origin = geometry::frame_origin(*m);
  const geometry::Bounds b{local.lo + origin, local.hi + origin};
  EXPECT_NEAR(b.lo.x, 2.0, kFloat);
  EXPECT_NEAR(b.hi.x, 3.0, kFloat);
  EXPECT_NEAR(b.lo.y, -1.0, kFloat);
  EXPECT_NEAR(b.lo.z, 0.0, kFloat);
  EXPECT_NEAR(geometry::total_area_m2(*m), 6.0, 1e-5);
}

TEST(MeshFileOccluder, MissingFileIsAnErrorNamingThePath) {
  Occluder o;
  o.kind = Kind::mesh_file;
  o.mesh_path = "/tmp/uvdose_no_such_dir_for_occluders/garden_shed.obj";
  auto m = occluder_mesh(o, HeadFrame{});
  ASSERT_FALSE(m);
  EXPECT_NE(m.message().find(o.mesh_path), std::string::npos) << m.message();
  o.mesh_path.clear();
  auto empty = occluder_mesh(o, HeadFrame{});
  ASSERT_FALSE(empty);
  EXPECT_NE(empty.message().find("mesh_path"), std::string::npos) << empty.message();
}

}  // namespace
}  // namespace uvdose::visibility
