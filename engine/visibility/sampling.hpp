// Low-discrepancy directions for view factors: the first two Sobol dimensions (a (0,2)-sequence),
// Owen-scrambled per vertex with Burley's hash-based nested uniform scramble, mapped to a
// cosine-weighted hemisphere through Shirley-Chiu's concentric disk (which keeps strata compact).
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

#include "engine/geometry/vec3.hpp"

namespace uvdose::visibility {

// Bumped whenever the directions a vertex gets, or how their counts become factors, change: part
// of the view-factor cache key (2: the horizon split is exact, view_factors.hpp).
inline constexpr std::uint32_t kSamplerVersion = 2;

constexpr std::uint32_t reverse_bits(std::uint32_t x) {
  x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
  x = ((x >> 8) & 0x00ff00ffu) | ((x & 0x00ff00ffu) << 8);
  return (x >> 16) | (x << 16);
}

// Second Sobol dimension as a bit pattern (the first is reverse_bits(i)).
constexpr std::uint32_t sobol_dimension1(std::uint32_t i) {
  std::uint32_t r = 0;
  for (std::uint32_t v = 1u << 31; i; i >>= 1, v ^= v >> 1)
    if (i & 1u) r ^= v;
  return r;
}

constexpr std::uint32_t hash32(std::uint32_t x) {  // lowbias32 (C. Wellons)
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}

// Owen scramble of a 32-bit fixed-point coordinate given bit-reversed (Burley 2020, after Laine and
// Karras): the scramble works on the reversed bits, so a table of reversed coordinates saves a
// reversal per coordinate (owen_scramble(x, seed) == owen_scramble_reversed(reverse_bits(x), seed)).
constexpr std::uint32_t owen_scramble_reversed(std::uint32_t x, std::uint32_t seed) {
  x += seed;
  x ^= x * 0x6c50b47cu;
  x ^= x * 0xb82f1e52u;
  x ^= x * 0xc7afe638u;
  x ^= x * 0x8d22f6e6u;
  return reverse_bits(x);
}
constexpr std::uint32_t owen_scramble(std::uint32_t x, std::uint32_t seed) {
  return owen_scramble_reversed(reverse_bits(x), seed);
}

inline float to_unit_float(std::uint32_t bits) { return float(bits >> 8) * 0x1p-24f; }  // in [0, 1)

// Cosine-weighted direction in the local frame (z along the normal) for u in [0,1)^2; z > 0.
// Which of the disk's two wedge pairs a point falls in is a coin toss for the branch predictor, so
// both are chosen by selects (the compiler's conditional moves), with the arithmetic of each as it
// was: the same bits as branches would give.
inline void concentric_cosine_direction(float u0, float u1, float& x, float& y, float& z) {
  const float a = 2.0f * u0 - 1.0f, b = 2.0f * u1 - 1.0f;
  const bool first_pair = std::abs(a) > std::abs(b);  // |a| > |b|: the wedges about the x axis
  const float r = first_pair ? a : b, den = first_pair ? a : b, num = first_pair ? b : a;
  const float ratio = den != 0.0f ? num / den : 0.0f;  // den = 0 only at the disk's centre (a = b = 0)
  const float wedge = float(std::numbers::pi / 4) * ratio;
  const float phi = den == 0.0f ? 0.0f : first_pair ? wedge : float(std::numbers::pi / 2) - wedge;
  x = r * std::cos(phi);
  y = r * std::sin(phi);
  z = std::sqrt(std::max(0.0f, 1.0f - x * x - y * y));
}

// Frame about a unit normal whose tangent is horizontal, so that turning a mesh about the vertical
// turns its sample directions with it.
struct TangentFrame {
  geometry::Vec3 t, b, n;
  explicit TangentFrame(geometry::Vec3 normal) : n(normal) {
    const double h = std::hypot(n.x, n.y);
    t = h > 1e-9 ? geometry::Vec3{-n.y / h, n.x / h, 0.0} : geometry::Vec3{1, 0, 0};
    b = cross(n, t);
  }
  geometry::Vec3 to_world(double x, double y, double z) const { return t * x + b * y + n * z; }
};

}  // namespace uvdose::visibility
