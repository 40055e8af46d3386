// Mesh files through assimp: units, up axis, zones (groups, materials, sidecar CSV), kept groups,
// merging and zero-area triangles, load errors that name the file, and the PLY writer round trip.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "engine/geometry/mesh_io.hpp"
#include "tests/engine/geometry/test_meshes.hpp"

namespace uvdose::geometry {
namespace {

namespace fs = std::filesystem;

class MeshIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("uvdose_mesh_io_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                                       "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  std::string write(const std::string& name, const std::string& text) {
    const auto p = (dir / name).string();
    std::ofstream(p) << text;
    return p;
  }
  fs::path dir;
};

const char* kObj =
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\n"
    "g head\nusemtl skin_a\nf 1 2 3\n"
    "g arm\nusemtl skin_b\nf 2 4 3\nusemtl skin_a\nf 1 2 5\n";

TEST_F(MeshIo, ObjZonesFromGroupsAndMaterials) {
  const auto path = write("t.obj", kObj);
  auto by_group = load_mesh(path, {});
  ASSERT_TRUE(by_group) << by_group.message();
  EXPECT_EQ(by_group->vertex_count(), 5u);  // per-corner copies merged
  EXPECT_EQ(by_group->triangles.size(), 3u);
  std::set<std::string> groups(by_group->zone_names.begin(), by_group->zone_names.end());
  EXPECT_EQ(groups, (std::set<std::string>{"head", "arm"}));
  MeshLoadOptions o;
  o.zones = ZoneSource::materials;
  auto by_mat = load_mesh(path, o);
  ASSERT_TRUE(by_mat);
  std::set<std::string> mats(by_mat->zone_names.begin(), by_mat->zone_names.end());
  EXPECT_EQ(mats, (std::set<std::string>{"skin_a", "skin_b"}));
}

TEST_F(MeshIo, KeepGroupsDropsOtherGeometry) {
  const auto path = write("t.obj", kObj);
  MeshLoadOptions o;
  o.keep_groups = {"head"};
  auto m = load_mesh(path, o);
  ASSERT_TRUE(m) << m.message();
  EXPECT_EQ(m->triangles.size(), 1u);
  EXPECT_EQ(m->vertex_count(), 3u);
  o.keep_groups = {"helper_geometry"};
  auto none = load_mesh(path, o);
  ASSERT_FALSE(none);
  EXPECT_NE(none.message().find("helper_geometry"), std::string::npos);
}

TEST_F(MeshIo, UnitsAndUpAxisMapToMetresZUp) {
  // One triangle, Y up, facing +Z, in decimetres: (x, y, z) -> (-x, z, y) / 10 m.
  const auto path = write("t.obj", "v 1 2 3\nv 4 5 6\nv 7 8 10\nf 1 2 3\n");
  MeshLoadOptions o;
  o.unit = LengthUnit::dm;
  o.up = UpAxis::y;
  auto m = load_mesh(path, o);
  ASSERT_TRUE(m) << m.message();
  EXPECT_FLOAT_EQ(m->positions_m[0][0], -0.1f);
  EXPECT_FLOAT_EQ(m->positions_m[0][1], 0.3f);
  EXPECT_FLOAT_EQ(m->positions_m[0][2], 0.2f);
  o.unit = LengthUnit::mm;
  o.up = UpAxis::z;
  auto mm = load_mesh(path, o);
  EXPECT_FLOAT_EQ(mm->positions_m[2][2], 0.010f);
}

TEST_F(MeshIo, ZeroAreaTrianglesAreDroppedAndCounted) {
  RawMesh raw;
  raw.positions_m = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0}, {0, 0, 0}};
  raw.triangles = {{0, 1, 2}, {0, 1, 3}, {4, 0, 1}};  // a collinear one; one using a copy of vertex 0
  FinishReport rep;
  auto m = finish_mesh(raw, "x", &rep);
  ASSERT_TRUE(m);
  EXPECT_EQ(rep.dropped_triangles, 2u);  // collinear, and degenerate once the copy merges into vertex 0
  EXPECT_EQ(rep.merged_vertices, 1u);
  EXPECT_EQ(m->vertex_count(), 3u);
  EXPECT_NEAR(total_area_m2(*m), 0.5, 1e-12);
  for (double a : m->vertex_area_m2) EXPECT_NEAR(a, 0.5 / 3, 1e-12);
}

TEST_F(MeshIo, ErrorsNameTheFileAndTheFault) {
  const std::string ply_head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const auto nan_path = write("nan.ply", ply_head + "0 0 0\n1 0 nan\n0 1 0\n3 0 1 2\n");
  auto nan = load_mesh(nan_path);
  ASSERT_FALSE(nan);
  EXPECT_NE(nan.message().find(nan_path), std::string::npos);
  EXPECT_NE(nan.message().find("non-finite"), std::string::npos);
  const auto range_path = write("range.ply", ply_head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  auto range = load_mesh(range_path);
  ASSERT_FALSE(range);
  EXPECT_NE(range.message().find(range_path), std::string::npos);
  EXPECT_NE(range.message().find("out of range"), std::string::npos);
  const auto empty_path = write("empty.ply", "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
                                             "property float z\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n");
  auto empty = load_mesh(empty_path);
  ASSERT_FALSE(empty);
  EXPECT_NE(empty.message().find(empty_path), std::string::npos);
  auto missing = load_mesh((dir / "nope.ply").string());
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.message().find("nope.ply"), std::string::npos);
  auto bad_obj = load_mesh(write("bad.obj", "v 0 0 0\nv 1 0 0\nf 1 2 9\n"));
  ASSERT_FALSE(bad_obj);
  EXPECT_NE(bad_obj.message().find("bad.obj"), std::string::npos);
}

// Found by tests/fuzz/fuzz_mesh_io: assimp 5.2.5 read past its buffer (a segfault) on a binary PLY
// header without end_header; load_mesh now refuses a header of the wrong shape before assimp.
TEST_F(MeshIo, MalformedPlyHeadersAreRefusedBeforeAssimp) {
  const std::string vertices(48, '\0');
  const auto no_end = write("no_end.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\n"
                                          "property float y\nproperty float z\nelement" + vertices);
  auto r = load_mesh(no_end);
  ASSERT_FALSE(r);
  EXPECT_NE(r.message().find(no_end), std::string::npos);
  EXPECT_NE(r.message().find("end_header"), std::string::npos);
  auto junk = load_mesh(write("junk.ply", "ply\nformat ascii 1.0\nprope{ty float z\nend_header\n"));
  ASSERT_FALSE(junk);
  EXPECT_NE(junk.message().find("header line 3"), std::string::npos);
  EXPECT_FALSE(load_mesh(write("magic.ply", "plyx\nend_header\n")));
}

TEST_F(MeshIo, PlyRoundTripWithSidecarZonesBinaryAndAscii) {
  Mesh m = testing::icosphere(2, 1.0, {0, 0, 2});
  m.zone_names = {"north", "south"};
  for (std::size_t i = 0; i < m.vertex_count(); ++i) m.vertex_zone[i] = m.positions_m[i][1] > 0 ? 0 : 1;
  std::vector<std::array<std::uint8_t, 3>> rgb(m.vertex_count(), {200, 10, 10});
  for (bool binary : {true, false}) {
    PlyWriteOptions w;
    w.binary = binary;
    w.vertex_rgb = rgb;
    const auto ply = (dir / (binary ? "b.ply" : "a.ply")).string();
    const auto csv = (dir / "zones.csv").string();
    ASSERT_TRUE(write_ply(m, ply, w));
    ASSERT_TRUE(write_zone_csv(m, csv));
    MeshLoadOptions o;
    o.zone_csv_path = csv;
    auto back = load_mesh(ply, o);
    ASSERT_TRUE(back) << back.message();
    ASSERT_EQ(back->vertex_count(), m.vertex_count());
    for (std::size_t i = 0; i < m.vertex_count(); ++i) {
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(back->positions_m[i][c], m.positions_m[i][c], 1e-6);
      ASSERT_EQ(back->zone_names[back->vertex_zone[i]], m.zone_names[m.vertex_zone[i]]);
    }
  }
}

TEST_F(MeshIo, ZoneCsvErrorsNameTheLine) {
  Mesh m = testing::icosphere(1, 1.0, {0, 0, 2});
  const auto ply = (dir / "s.ply").string();
  ASSERT_TRUE(write_ply(m, ply));
  MeshLoadOptions o;
  o.zone_csv_path = write("z.csv", "vertex_index,zone\n0,head\n99999,arm\n");
  auto r = load_mesh(ply, o);
  ASSERT_FALSE(r);
  EXPECT_NE(r.message().find("line 3"), std::string::npos) << r.message();
  o.zone_csv_path = write("z2.csv", "vertex_index,zone\n0,head\n");
  auto partial = load_mesh(ply, o);
  ASSERT_FALSE(partial);
  EXPECT_NE(partial.message().find("no zone for vertex 1"), std::string::npos) << partial.message();
}

// A 2 m x 1 mm strip of triangles at Swiss LV95 coordinates (2.6e6 m east, 1.2e6 m north, 500 m up),
// where float alone resolves 0.25 m: every vertex must come back within a micrometre.
struct SurveyStrip {
  std::vector<Vec3> world;
  std::vector<std::array<std::uint32_t, 3>> triangles;
};
SurveyStrip survey_strip() {
  SurveyStrip s;
  const Vec3 at{2600000.123, 1200000.456, 500.0};
  for (int i = 0; i <= 20; ++i) {
    s.world.push_back(at + Vec3{0.1 * i, 0, 0});
    s.world.push_back(at + Vec3{0.1 * i, 0.001, 0.0005 * i});
  }
  for (std::uint32_t i = 0; i < 20; ++i) {
    s.triangles.push_back({2 * i, 2 * i + 2, 2 * i + 1});
    s.triangles.push_back({2 * i + 1, 2 * i + 2, 2 * i + 3});
  }
  return s;
}

void expect_survey_strip(const Result<Mesh>& m, const SurveyStrip& s) {
  ASSERT_TRUE(m) << m.message();
  ASSERT_EQ(m->triangles.size(), s.triangles.size());  // none lost to float precision
  ASSERT_EQ(m->vertex_count(), s.world.size());
  EXPECT_NE(m->frame_origin_m[0], 0.0);
  for (std::size_t i = 0; i < m->vertex_count(); ++i) {
    // finish_mesh keeps vertices in first-use order: match each to the nearest original.
    const Vec3 p = world_position(*m, i);
    double best = 1e300;
    for (const Vec3& q : s.world) best = std::min(best, length(p - q));
    ASSERT_LT(best, 1e-6) << "vertex " << i;
  }
}

TEST_F(MeshIo, SurveyCoordinatesKeepMicrometresInObjAsciiPlyAndDoublePly) {
  const SurveyStrip s = survey_strip();
  char buf[128];
  std::string obj, ascii_ply, binary_ply;
  for (const Vec3& p : s.world) {
    std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g", p.x, p.y, p.z);
    obj += std::string("v ") + buf + "\n";
    ascii_ply += std::string(buf) + "\n";
  }
  for (const auto& t : s.triangles) {
    obj += "f " + std::to_string(t[0] + 1) + " " + std::to_string(t[1] + 1) + " " + std::to_string(t[2] + 1) + "\n";
    ascii_ply += "3 " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]) + "\n";
  }
  const std::string head = "ply\nformat FORMAT 1.0\nelement vertex " + std::to_string(s.world.size()) +
                           "\nproperty double x\nproperty double y\nproperty double z\nelement face " +
                           std::to_string(s.triangles.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  auto with_format = [&](const std::string& f) {
    std::string h = head;
    h.replace(h.find("FORMAT"), 6, f);
    return h;
  };
  std::string bin = with_format("binary_little_endian");
  for (const Vec3& p : s.world)
    for (double c : {p.x, p.y, p.z}) bin.append(reinterpret_cast<const char*>(&c), 8);
  for (const auto& t : s.triangles) {
    bin.push_back(char(3));
    for (auto v : t) {
      const auto i = std::int32_t(v);
      bin.append(reinterpret_cast<const char*>(&i), 4);
    }
  }
  expect_survey_strip(load_mesh(write("lv95.obj", obj)), s);
  expect_survey_strip(load_mesh(write("lv95_ascii.ply", with_format("ascii") + ascii_ply)), s);
  expect_survey_strip(load_mesh(write("lv95_double.ply", bin)), s);
  // Written back (double coordinates for a recentred mesh) and read again: still exact.
  auto m = load_mesh((dir / "lv95.obj").string());
  ASSERT_TRUE(m);
  ASSERT_TRUE(write_ply(*m, (dir / "back.ply").string()));
  expect_survey_strip(load_mesh((dir / "back.ply").string()), s);
}

TEST_F(MeshIo, MeshTooLargeForFloatIsRefusedNamingTheCount) {
  // Millimetre triangles 1e8 m apart in one mesh: float resolves about 8 m across it.
  RawMesh raw;
  std::vector<Vec3> world;
  for (double x : {0.0, 1e8})
    for (Vec3 d : {Vec3{0, 0, 0}, Vec3{0.001, 0, 0}, Vec3{0, 0.001, 0}}) world.push_back(Vec3{x, 0, 0} + d);
  raw.triangles = {{0, 1, 2}, {3, 4, 5}};
  auto st = set_world_positions(raw, world, "huge.obj");
  ASSERT_FALSE(st);
  EXPECT_NE(st.message().find("huge.obj"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("of 2 triangles"), std::string::npos) << st.message();
}

TEST_F(MeshIo, MeshNearTheOriginKeepsFrameOriginZero) {
  RawMesh raw;
  const std::vector<Vec3> world = {{0, 0, 0}, {1, 0, 0}, {0, 1, 1.7}};
  raw.triangles = {{0, 1, 2}};
  ASSERT_TRUE(set_world_positions(raw, world, "body"));
  EXPECT_EQ(raw.frame_origin_m, (std::array<double, 3>{0, 0, 0}));
  EXPECT_EQ(raw.positions_m[2][2], 1.7f);
}

}  // namespace
}  // namespace uvdose::geometry
