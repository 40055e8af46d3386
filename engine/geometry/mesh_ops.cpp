// Mesh finishing: merge, clean, normals and vertex areas (see mesh_ops.hpp).
#include "engine/geometry/mesh_ops.hpp"

#include <spdlog/spdlog.h>

#include <bit>
#include <cmath>
#include <unordered_map>

namespace uvdose::geometry {
namespace {

struct PositionKey {
  std::uint32_t bits[3];
  bool operator==(const PositionKey& o) const {
    return bits[0] == o.bits[0] && bits[1] == o.bits[1] && bits[2] == o.bits[2];
  }
};
struct PositionKeyHash {
  std::size_t operator()(const PositionKey& k) const {
    std::uint64_t h = 1469598103934665603ull;
    for (std::uint32_t b : k.bits) h = (h ^ b) * 1099511628211ull;
    return std::size_t(h);
  }
};

PositionKey key_of(const Vec3f& p) {
  PositionKey k;
  for (int i = 0; i < 3; ++i) k.bits[i] = std::bit_cast<std::uint32_t>(p[i] == 0.0f ? 0.0f : p[i]);  // -0 == +0
  return k;
}

Vec3 face_cross(const std::vector<Vec3f>& p, const std::array<std::uint32_t, 3>& t) {
  const Vec3 a(p[t[0]]), b(p[t[1]]), c(p[t[2]]);
  return cross(b - a, c - a);
}

}  // namespace

void Bounds::add(Vec3 p) {
  lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
  hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
}

Bounds bounds_of(const Mesh& mesh) {
  Bounds b;
  for (const auto& p : mesh.positions_m) b.add(Vec3(p));
  return b;
}

Result<Mesh> finish_mesh(RawMesh raw, const std::string& source, FinishReport* report) {
  FinishReport rep;
  const std::size_t n = raw.positions_m.size();
  if (n == 0 || raw.triangles.empty()) return make_error(source + ": empty mesh (no vertices or no triangles)");
  if (!raw.vertex_zone.empty() && raw.vertex_zone.size() != n)
    return make_error(source + ": " + std::to_string(raw.vertex_zone.size()) + " zone labels for " +
                      std::to_string(n) + " vertices");
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(raw.positions_m[i][c]))
        return make_error(source + ": vertex " + std::to_string(i) + " has a non-finite coordinate " +
                          "xyz"[c] + " = " + std::to_string(raw.positions_m[i][c]));
  for (std::size_t f = 0; f < raw.triangles.size(); ++f)
    for (int c = 0; c < 3; ++c)
      if (raw.triangles[f][c] >= n)
        return make_error(source + ": face " + std::to_string(f) + " vertex index " +
                          std::to_string(raw.triangles[f][c]) + " is out of range (" + std::to_string(n) +
                          " vertices)");

  // Merge exact duplicates (file formats that store a vertex per face corner).
  std::vector<std::uint32_t> remap(n);
  std::unordered_map<PositionKey, std::uint32_t, PositionKeyHash> first;
  first.reserve(n);
  std::vector<std::uint32_t> kept;  // merged index -> original index of its first occurrence
  for (std::size_t i = 0; i < n; ++i) {
    auto [it, inserted] = first.emplace(key_of(raw.positions_m[i]), std::uint32_t(kept.size()));
    if (inserted) kept.push_back(std::uint32_t(i));
    else ++rep.merged_vertices;
    remap[i] = it->second;
  }

  // Drop triangles whose area is zero to float precision relative to the mesh size.
  Bounds b;
  for (const auto& p : raw.positions_m) b.add(Vec3(p));
  const double min_twice_area = 1e-14 * std::max(b.diagonal() * b.diagonal(), 1e-30);
  std::vector<std::array<std::uint32_t, 3>> triangles;
  triangles.reserve(raw.triangles.size());
  for (const auto& t0 : raw.triangles) {
    std::array<std::uint32_t, 3> t{remap[t0[0]], remap[t0[1]], remap[t0[2]]};
    const bool degenerate = t[0] == t[1] || t[1] == t[2] || t[0] == t[2] ||
                            length(face_cross(raw.positions_m, t0)) <= min_twice_area;
    if (degenerate) ++rep.dropped_triangles;
    else triangles.push_back(t);
  }
  if (triangles.empty()) return make_error(source + ": every triangle has zero area");

  // Keep only vertices some triangle uses, in order of first occurrence.
  std::vector<std::uint32_t> final_index(kept.size(), UINT32_MAX);
  Mesh mesh;
  for (auto& t : triangles)
    for (auto& v : t) {
      if (final_index[v] == UINT32_MAX) {
        final_index[v] = std::uint32_t(mesh.positions_m.size());
        mesh.positions_m.push_back(raw.positions_m[kept[v]]);
        if (!raw.vertex_zone.empty()) mesh.vertex_zone.push_back(raw.vertex_zone[kept[v]]);
      }
      v = final_index[v];
    }
  rep.unreferenced_vertices = kept.size() - mesh.positions_m.size();
  mesh.triangles = std::move(triangles);
  mesh.zone_names = std::move(raw.zone_names);
  if (mesh.vertex_zone.empty()) {
    mesh.vertex_zone.assign(mesh.positions_m.size(), 0);
    if (mesh.zone_names.empty()) mesh.zone_names = {"skin"};
  }
  recompute_normals_and_areas(mesh);

  if (rep.dropped_triangles > 0)
    spdlog::warn("{}: dropped {} zero-area triangle(s) of {}", source, rep.dropped_triangles, raw.triangles.size());
  if (report) *report = rep;
  return mesh;
}

void recompute_normals_and_areas(Mesh& mesh) {
  const std::size_t n = mesh.positions_m.size();
  std::vector<Vec3> sum(n);
  mesh.vertex_area_m2.assign(n, 0.0);
  for (const auto& t : mesh.triangles) {
    const Vec3 c = face_cross(mesh.positions_m, t);  // |c| = 2 x area: area-weighted
    const double third_area = length(c) / 6.0;
    for (auto v : t) {
      sum[v] += c;
      mesh.vertex_area_m2[v] += third_area;
    }
  }
  mesh.normals.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 nn = normalize(sum[i]);
    if (length(nn) == 0) nn = {0, 0, 1};  // opposite faces cancel exactly: any unit vector will do
    mesh.normals[i] = nn.to_float();
  }
}

double total_area_m2(const Mesh& mesh) {
  double a = 0;
  for (double v : mesh.vertex_area_m2) a += v;
  return a;
}

void transform(Mesh& mesh, const Mat3& rotation, Vec3 offset) {
  for (auto& p : mesh.positions_m) p = (rotation * Vec3(p) + offset).to_float();
  for (auto& nn : mesh.normals) nn = normalize(rotation * Vec3(nn)).to_float();
}

void append(Mesh& into, const Mesh& other) {
  const auto base = std::uint32_t(into.positions_m.size());
  into.positions_m.insert(into.positions_m.end(), other.positions_m.begin(), other.positions_m.end());
  into.normals.insert(into.normals.end(), other.normals.begin(), other.normals.end());
  into.vertex_area_m2.insert(into.vertex_area_m2.end(), other.vertex_area_m2.begin(), other.vertex_area_m2.end());
  for (auto t : other.triangles) into.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  for (std::size_t i = 0; i < other.vertex_count(); ++i) {
    const std::string& name = other.zone_names.at(other.vertex_zone.at(i));
    std::size_t z = 0;
    while (z < into.zone_names.size() && into.zone_names[z] != name) ++z;
    if (z == into.zone_names.size()) into.zone_names.push_back(name);
    into.vertex_zone.push_back(std::uint16_t(z));
  }
}

}  // namespace uvdose::geometry
