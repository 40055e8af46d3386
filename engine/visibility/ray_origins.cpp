// Scale-free ray origins (see ray_origins.hpp).
#include "engine/visibility/ray_origins.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/geometry/vec3.hpp"

namespace uvdose::visibility {

using geometry::Vec3;

std::vector<double> ray_offsets_m(const geometry::Mesh& mesh) {
  const std::size_t n = mesh.vertex_count();
  std::vector<double> magnitude(n, 0.0);
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const double edge = length(Vec3(mesh.positions_m[t[k]]) - Vec3(mesh.positions_m[t[(k + 1) % 3]]));
      magnitude[t[k]] = std::max(magnitude[t[k]], edge);
      magnitude[t[(k + 1) % 3]] = std::max(magnitude[t[(k + 1) % 3]], edge);
    }
  std::vector<double> offset(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = mesh.positions_m[i];
    const double m = std::max({magnitude[i], double(std::abs(p[0])), double(std::abs(p[1])), double(std::abs(p[2])),
                               double(std::numeric_limits<float>::min())});
    // Spacing of floats in [2^e, 2^(e+1)) containing m: 2^(e - 23).
    offset[i] = kRayOriginUlps * std::ldexp(1.0, std::ilogb(m) - 23);
  }
  return offset;
}

std::vector<geometry::Vec3f> ray_origins(const geometry::Mesh& mesh) {
  const auto offset = ray_offsets_m(mesh);
  std::vector<geometry::Vec3f> origins(mesh.vertex_count());
  for (std::size_t i = 0; i < origins.size(); ++i) {
    const Vec3 p(mesh.positions_m[i]), nrm(mesh.normals[i]);
    geometry::Vec3f o = (p + nrm * offset[i]).to_float();
    // Rounding to float moves each coordinate by at most half a spacing, far less than the offset;
    // should it ever eat half of it, step outwards one float at a time along the normal's signs.
    for (int guard = 0; dot(Vec3(o) - p, nrm) < 0.5 * offset[i] && guard < 64; ++guard)
      for (int c = 0; c < 3; ++c)
        if (nrm[c] != 0) o[std::size_t(c)] = std::nextafter(o[std::size_t(c)], nrm[c] > 0 ? 1e30f : -1e30f);
    origins[i] = o;
  }
  return origins;
}

}  // namespace uvdose::visibility
