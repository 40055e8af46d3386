// Property test (issue 13 item 10): whatever minutes the limits let through (random readings,
// extremes on and beyond the plausible range, NaN, huge finite values, any zenith, any mu_min in its
// range) and whatever random meshes (random shapes, sizes, jitter, placements up to 10 km away),
// every view factor, irradiance and accumulated dose stays finite and non-negative.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "common/units.hpp"
#include "engine/dose/accumulator.hpp"
#include "engine/exposure/posed_body.hpp"
#include "engine/geometry/mesh_ops.hpp"
#include "engine/sky/derive.hpp"
#include "tests/engine/geometry/test_meshes.hpp"

namespace uvdose::exposure {
namespace {

using geometry::Mesh;
using geometry::Vec3;
namespace gt = geometry::testing;

// A random scene mesh: one to three shapes (sphere, cube, tube), jittered, standing on or above the
// ground, the whole moved by up to 10 km horizontally through the double-precision path.
Mesh random_mesh(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  Mesh m;
  const int parts = 1 + int(rng() % 3);
  for (int k = 0; k < parts; ++k) {
    const double size = 0.05 + 2 * u(rng);
    const Vec3 at{4 * u(rng) - 2, 4 * u(rng) - 2, u(rng) < 0.3 ? 0.0 : 2 * u(rng)};
    Mesh part;
    switch (rng() % 3) {
      case 0: part = gt::icosphere(1 + int(rng() % 2), size / 2, at + Vec3{0, 0, size / 2}); break;
      case 1: part = gt::cube(size, 1 + int(rng() % 4), at); break;
      default: part = gt::tube(size / 2, at.z, at.z + size, 8 + int(rng() % 24), 1 + int(rng() % 4), rng() % 2 == 0); break;
    }
    if (k == 0) m = std::move(part);
    else geometry::append(m, part);
  }
  const Vec3 shift = u(rng) < 0.5 ? Vec3{} : Vec3{2e4 * u(rng) - 1e4, 2e4 * u(rng) - 1e4, 0};
  std::vector<Vec3> world;
  const double jitter = 1e-3 * u(rng);
  for (std::size_t i = 0; i < m.vertex_count(); ++i) {
    Vec3 p = geometry::world_position(m, i) + shift;
    p += Vec3{jitter * (u(rng) - 0.5), jitter * (u(rng) - 0.5), jitter * u(rng)};  // never pushed under the ground
    world.push_back(p);
  }
  geometry::RawMesh raw;
  raw.triangles = m.triangles;
  EXPECT_TRUE(geometry::set_world_positions(raw, world, "random mesh"));
  return geometry::finish_mesh(std::move(raw), "random mesh").value();
}

// A reading the limits let through or reject: random in and beyond the plausible range, the edges,
// huge finite values, subnormals, NaN and infinities, or missing.
std::optional<double> random_reading(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  static const double kEdges[] = {0.0,
                                  -0.0,
                                  units::kMinPlausibleWm2,
                                  units::kMaxPlausibleWm2,
                                  std::nextafter(units::kMaxPlausibleWm2, 10.0),
                                  1e307,
                                  -1e307,
                                  std::numeric_limits<double>::max(),
                                  std::numeric_limits<double>::denorm_min(),
                                  std::numeric_limits<double>::quiet_NaN(),
                                  std::numeric_limits<double>::infinity(),
                                  -std::numeric_limits<double>::infinity()};
  const double pick = u(rng);
  if (pick < 0.1) return std::nullopt;
  if (pick < 0.3) return kEdges[rng() % std::size(kEdges)];
  return -0.02 + 1.6 * u(rng);
}

double random_zenith(std::mt19937_64& rng) {
  static const double kEdges[] = {0.0, 89.9999, 90.0, std::nextafter(90.0, 0.0), 179.99, 180.0};
  std::uniform_real_distribution<double> u(0, 1);
  return u(rng) < 0.3 ? kEdges[rng() % std::size(kEdges)] : 180 * u(rng);
}

bool finite_non_negative(double v) { return std::isfinite(v) && v >= 0; }

TEST(FiniteResultsProperty, RandomMinutesOnRandomMeshesGiveFiniteNonNegativeDoses) {
  std::mt19937_64 rng(20261216);
  std::uniform_real_distribution<double> u(0, 1);
  VisibilityOptions vo;
  vo.directions = 64;
  vo.threads = 2;
  for (int scene = 0; scene < 12; ++scene) {
    SCOPED_TRACE("scene " + std::to_string(scene));
    Mesh mesh = random_mesh(rng);
    auto body = PosedBody::build(mesh, {}, vo);
    ASSERT_TRUE(body) << body.message();
    const auto sky = (*body)->f_sky(), gnd = (*body)->f_gnd();
    for (std::size_t i = 0; i < sky.size(); ++i) {
      ASSERT_TRUE(finite_non_negative(sky[i]) && finite_non_negative(gnd[i])) << i;
      ASSERT_LE(sky[i] + gnd[i], 1.0f + 1e-6f) << i;
    }
    auto acc = dose::DoseAccumulator::create((*body)->mesh()).value();
    VertexIrradiance e;
    for (int minute = 0; minute < 60; ++minute) {
      sky::Measurements m{random_reading(rng), random_reading(rng), random_reading(rng), random_reading(rng)};
      const double zenith = random_zenith(rng);
      sky::DeriveOptions o;
      o.unit = sky::IrradianceUnit(rng() % 4);
      o.mu_min = sky::kMuMinLowest + (sky::kMuMinHighest - sky::kMuMinLowest) * (u(rng) < 0.3 ? 0.0 : u(rng));
      o.albedo = u(rng);
      if (u(rng) < 0.5) o.diffuse_fraction = u(rng);
      const sky::Components c = sky::derive_components(m, zenith, o);
      ASSERT_TRUE(finite_non_negative(c.direct_normal_wm2) && finite_non_negative(c.diffuse_wm2) &&
                  finite_non_negative(c.reflected_wm2) && finite_non_negative(c.global_wm2))
          << "minute " << minute << ": zenith " << zenith << " gave E_b " << c.direct_normal_wm2 << ", E_d "
          << c.diffuse_wm2 << ", E_r " << c.reflected_wm2;
      (*body)->irradiance({zenith, 360 * u(rng)}, 360 * u(rng), c, nullptr, e);
      for (std::size_t i = 0; i < e.direct_wm2.size(); ++i)
        ASSERT_TRUE(finite_non_negative(e.direct_wm2[i]) && finite_non_negative(e.diffuse_wm2[i]) &&
                    finite_non_negative(e.reflected_wm2[i]))
            << "minute " << minute << ", vertex " << i;
      acc.add(e, 60.0);
    }
    for (const auto& z : acc.all_zone_doses()) {
      EXPECT_TRUE(finite_non_negative(z.mean.total_jm2())) << z.zone;
      EXPECT_TRUE(finite_non_negative(z.max_total_jm2)) << z.zone;
    }
  }
}

}  // namespace
}  // namespace uvdose::exposure
