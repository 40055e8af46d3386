// Analytic test shapes for the geometry tests: icosphere, subdivided cube, tilted plane, open tube.
#pragma once

#include <cmath>
#include <map>
#include <numbers>
#include <utility>

#include "engine/geometry/mesh_ops.hpp"

namespace uvdose::geometry::testing {

inline Mesh finished(RawMesh raw) { return finish_mesh(std::move(raw), "test mesh").value(); }

// Icosphere of `level` subdivisions (level 3: 642 vertices) of radius r centred at c.
inline Mesh icosphere(int level, double r, Vec3 c) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  std::vector<Vec3> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : v) p = normalize(p);
  std::vector<std::array<std::uint32_t, 3>> f = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11},
                                                 {1, 5, 9}, {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                                 {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8}, {3, 8, 9},
                                                 {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
    auto m = [&](std::uint32_t a, std::uint32_t b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back(normalize(v[a] + v[b]));
      return mid[key] = std::uint32_t(v.size() - 1);
    };
    std::vector<std::array<std::uint32_t, 3>> g;
    for (auto [a, b, cc] : f) {
      auto ab = m(a, b), bc = m(b, cc), ca = m(cc, a);
      g.push_back({a, ab, ca});
      g.push_back({b, bc, ab});
      g.push_back({cc, ca, bc});
      g.push_back({ab, bc, ca});
    }
    f = std::move(g);
  }
  RawMesh raw;
  for (auto& p : v) raw.positions_m.push_back((c + p * r).to_float());
  raw.triangles = f;
  return finished(std::move(raw));
}

// Axis-aligned cube of side a, each face split into k x k quads, lowest corner at `lo`.
inline Mesh cube(double a, int k, Vec3 lo) {
  RawMesh raw;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;
      const auto base = std::uint32_t(raw.positions_m.size());
      for (int i = 0; i <= k; ++i)
        for (int j = 0; j <= k; ++j) {
          double p[3];
          p[axis] = side * a;
          p[u] = a * i / k;
          p[w] = a * j / k;
          raw.positions_m.push_back((lo + Vec3{p[0], p[1], p[2]}).to_float());
        }
      for (int i = 0; i < k; ++i)
        for (int j = 0; j < k; ++j) {
          const std::uint32_t a0 = base + std::uint32_t(i * (k + 1) + j), a1 = a0 + std::uint32_t(k + 1);
          // Outward winding: u x w points along +axis, so flip on the low side.
          if (side == 1) {
            raw.triangles.push_back({a0, a1, a1 + 1});
            raw.triangles.push_back({a0, a1 + 1, a0 + 1});
          } else {
            raw.triangles.push_back({a0, a1 + 1, a1});
            raw.triangles.push_back({a0, a0 + 1, a1 + 1});
          }
        }
    }
  return finished(std::move(raw));
}

// A k x k grid on a square of side a centred at c, tilted by tilt_deg from horizontal about the x axis.
inline Mesh tilted_plane(double a, int k, double tilt_deg, Vec3 c) {
  RawMesh raw;
  const Mat3 r = Mat3::rotation(0, tilt_deg * std::numbers::pi / 180.0);
  for (int i = 0; i <= k; ++i)
    for (int j = 0; j <= k; ++j) raw.positions_m.push_back((c + r * Vec3{a * (double(i) / k - 0.5), a * (double(j) / k - 0.5), 0}).to_float());
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) {
      const std::uint32_t a0 = std::uint32_t(i * (k + 1) + j), a1 = a0 + std::uint32_t(k + 1);
      raw.triangles.push_back({a0, a1, a1 + 1});
      raw.triangles.push_back({a0, a1 + 1, a0 + 1});
    }
  return finished(std::move(raw));
}

// Open vertical tube (no caps): radius r, from z0 to z1, `sectors` around, `rings` high, outward normals.
inline Mesh tube(double r, double z0, double z1, int sectors, int rings, bool inward = false) {
  RawMesh raw;
  for (int i = 0; i <= rings; ++i)
    for (int j = 0; j < sectors; ++j) {
      const double phi = 2 * std::numbers::pi * j / sectors;
      raw.positions_m.push_back(Vec3{r * std::cos(phi), r * std::sin(phi), z0 + (z1 - z0) * i / rings}.to_float());
    }
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < sectors; ++j) {
      const auto a = std::uint32_t(i * sectors + j), b = std::uint32_t(i * sectors + (j + 1) % sectors);
      const auto c = b + std::uint32_t(sectors), d = a + std::uint32_t(sectors);
      if (inward) {
        raw.triangles.push_back({a, c, b});
        raw.triangles.push_back({a, d, c});
      } else {
        raw.triangles.push_back({a, b, c});
        raw.triangles.push_back({a, c, d});
      }
    }
  return finished(std::move(raw));
}

}  // namespace uvdose::geometry::testing
