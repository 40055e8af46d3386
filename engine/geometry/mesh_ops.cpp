// Mesh finishing: merge, clean, recentre, normals and vertex areas (see mesh_ops.hpp).
#include "engine/geometry/mesh_ops.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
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

// Twice the area below which a triangle counts as degenerate, relative to the squared mesh size.
constexpr double kDegenerateRelativeTwiceArea = 1e-14;

}  // namespace

Status set_world_positions(RawMesh& raw, std::span<const Vec3> world_m, const std::string& source) {
  Bounds b;
  double far_m = 0;
  for (const Vec3& p : world_m) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      return make_error(source + ": vertex " + std::to_string(&p - world_m.data()) + " has a non-finite coordinate");
    b.add(p);
    far_m = std::max({far_m, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
  }
  const Vec3 origin = !world_m.empty() && far_m > b.diagonal() ? (b.lo + b.hi) * 0.5 : Vec3{};
  raw.frame_origin_m = {origin.x, origin.y, origin.z};
  raw.positions_m.resize(world_m.size());
  for (std::size_t i = 0; i < world_m.size(); ++i) raw.positions_m[i] = (world_m[i] - origin).to_float();

  // Triangles that float rounding collapses or distorts, judged by each triangle's own size (the
  // mesh-relative test of finish_mesh would call a millimetre triangle in a 1e8 m mesh degenerate
  // and drop it with a mere warning).
  std::size_t collapsed = 0, example = 0;
  for (std::size_t f = 0; f < raw.triangles.size(); ++f) {
    const auto& t = raw.triangles[f];
    if (t[0] >= world_m.size() || t[1] >= world_m.size() || t[2] >= world_m.size()) continue;
    const Vec3 a = world_m[t[0]], b1 = world_m[t[1]], c = world_m[t[2]];
    const double own = std::max({dot(b1 - a, b1 - a), dot(c - b1, c - b1), dot(a - c, a - c)});
    const double exact = length(cross(b1 - a, c - a));
    if (exact <= kDegenerateRelativeTwiceArea * own) continue;  // degenerate in the input already
    const double rounded = length(face_cross(raw.positions_m, t));
    if (std::abs(rounded - exact) > 0.5 * exact && collapsed++ == 0) example = f;
  }
  if (collapsed > 0) {
    const double spacing_m = std::ldexp(1.0, std::ilogb(std::max(b.diagonal(), 1e-30)) - 23);
    return make_error(source + ": " + std::to_string(collapsed) + " of " + std::to_string(raw.triangles.size()) +
                      " triangles (the first: face " + std::to_string(example) +
                      ") lose their shape at float precision: the mesh spans " + std::to_string(b.diagonal()) +
                      " m, where float resolves about " + std::to_string(spacing_m) +
                      " m; split it into smaller meshes");
  }
  return Ok{};
}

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
  const double min_twice_area = kDegenerateRelativeTwiceArea * std::max(b.diagonal() * b.diagonal(), 1e-30);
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
  mesh.frame_origin_m = raw.frame_origin_m;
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
  std::vector<double> widest_angle(n, -1.0);
  std::vector<Vec3> widest_normal(n, Vec3{0, 0, 1});
  mesh.vertex_area_m2.assign(n, 0.0);
  for (const auto& t : mesh.triangles) {
    const Vec3 c = face_cross(mesh.positions_m, t);  // |c| = 2 x area
    const double twice_area = length(c);
    const double third_area = twice_area / 6.0;
    const Vec3 unit = twice_area > 0 ? c / twice_area : Vec3{};
    for (int k = 0; k < 3; ++k) {
      const auto v = t[k];
      mesh.vertex_area_m2[v] += third_area;
      if (twice_area == 0) continue;
      const Vec3 p(mesh.positions_m[v]);
      const Vec3 e1 = Vec3(mesh.positions_m[t[(k + 1) % 3]]) - p, e2 = Vec3(mesh.positions_m[t[(k + 2) % 3]]) - p;
      // atan2 of |cross| and dot: accurate for angles near 0 and pi, where acos of the cosine is not.
      const double angle = std::atan2(length(cross(e1, e2)), dot(e1, e2));
      sum[v] += unit * angle;
      if (angle > widest_angle[v]) {
        widest_angle[v] = angle;
        widest_normal[v] = unit;
      }
    }
  }
  mesh.normals.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    // Weighted normals that (nearly) cancel carry no direction: a sheet folded back on itself, or
    // the base of a fin on a non-manifold edge. The normal of the widest incident corner is a real
    // face's normal, so rays leave on a side some face has (a 0/0 average would point anywhere).
    const Vec3 nn = length(sum[i]) > 1e-6 ? normalize(sum[i]) : widest_normal[i];
    mesh.normals[i] = nn.to_float();
  }
}

OrientReport orient_outward(Mesh& mesh) {
  OrientReport rep;
  const std::size_t t_count = mesh.triangles.size();
  // Edges: undirected key -> the triangles using it and the direction each traverses it in.
  struct Use {
    std::uint32_t triangle;
    bool forward;  // traverses (lo, hi) from lo to hi
  };
  std::unordered_map<std::uint64_t, std::vector<Use>> edges;
  edges.reserve(t_count * 3 / 2 + 1);
  for (std::uint32_t f = 0; f < t_count; ++f)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = mesh.triangles[f][k], b = mesh.triangles[f][(k + 1) % 3];
      const std::uint64_t key = (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b);
      edges[key].push_back({f, a < b});
    }
  // Components by union-find over shared edges.
  std::vector<std::uint32_t> parent(t_count);
  for (std::uint32_t f = 0; f < t_count; ++f) parent[f] = f;
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& [key, uses] : edges)
    for (std::size_t i = 1; i < uses.size(); ++i) parent[find(uses[i].triangle)] = find(uses[0].triangle);
  std::unordered_map<std::uint32_t, std::size_t> component_of_root;
  std::vector<std::size_t> component(t_count);
  for (std::uint32_t f = 0; f < t_count; ++f)
    component[f] = component_of_root.emplace(find(f), component_of_root.size()).first->second;
  rep.components = component_of_root.size();
  std::vector<char> closed(rep.components, 1);
  for (const auto& [key, uses] : edges) {
    const std::size_t c = component[uses[0].triangle];
    if (uses.size() != 2) {
      closed[c] = 0;
      continue;
    }
    if (uses[0].forward == uses[1].forward) {
      closed[c] = 0;
      ++rep.inconsistent_edges;
    }
  }
  // Signed volume of each closed component, about its first vertex (small numbers, little rounding).
  std::vector<double> volume(rep.components, 0.0);
  std::vector<Vec3> anchor(rep.components);
  std::vector<char> anchored(rep.components, 0);
  for (std::uint32_t f = 0; f < t_count; ++f) {
    const std::size_t c = component[f];
    if (!closed[c]) continue;
    const auto& t = mesh.triangles[f];
    if (!anchored[c]) {
      anchor[c] = Vec3(mesh.positions_m[t[0]]);
      anchored[c] = 1;
    }
    const Vec3 a = Vec3(mesh.positions_m[t[0]]) - anchor[c], b = Vec3(mesh.positions_m[t[1]]) - anchor[c],
               d = Vec3(mesh.positions_m[t[2]]) - anchor[c];
    volume[c] += dot(a, cross(b, d)) / 6.0;
  }
  bool flipped = false;
  for (std::size_t c = 0; c < rep.components; ++c) {
    if (!closed[c]) {
      ++rep.open_components;
      continue;
    }
    ++rep.closed_components;
    if (volume[c] < 0) ++rep.flipped_components;
  }
  for (std::uint32_t f = 0; f < t_count; ++f)
    if (closed[component[f]] && volume[component[f]] < 0) {
      std::swap(mesh.triangles[f][1], mesh.triangles[f][2]);
      flipped = true;
    }
  if (flipped) recompute_normals_and_areas(mesh);
  return rep;
}

void flip_winding(Mesh& mesh) {
  for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
  recompute_normals_and_areas(mesh);
}

double total_area_m2(const Mesh& mesh) {
  double a = 0;
  for (double v : mesh.vertex_area_m2) a += v;
  return a;
}

void transform(Mesh& mesh, const Mat3& rotation, Vec3 offset) {
  const Vec3 origin = frame_origin(mesh);
  if (origin.x != 0 || origin.y != 0 || origin.z != 0) {
    const Vec3 moved = rotation * origin + offset;
    mesh.frame_origin_m = {moved.x, moved.y, moved.z};
    for (auto& p : mesh.positions_m) p = (rotation * Vec3(p)).to_float();
  } else {
    for (auto& p : mesh.positions_m) p = (rotation * Vec3(p) + offset).to_float();
  }
  for (auto& nn : mesh.normals) nn = normalize(rotation * Vec3(nn)).to_float();
}

void append(Mesh& into, const Mesh& other) {
  const auto base = std::uint32_t(into.positions_m.size());
  const Vec3 shift = frame_origin(other) - frame_origin(into);
  if (shift.x == 0 && shift.y == 0 && shift.z == 0) {
    into.positions_m.insert(into.positions_m.end(), other.positions_m.begin(), other.positions_m.end());
  } else {
    for (const auto& p : other.positions_m) into.positions_m.push_back((shift + Vec3(p)).to_float());
  }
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
