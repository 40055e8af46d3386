// How many hemisphere rays a vertex gets for its view factors: the estimator (fixed or adaptive),
// its budget and its target error. Plain values, shared by the engine's options and the cache key.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace uvdose::visibility {

// How many rays a vertex gets. `fixed` (the default): exactly `directions`. `adaptive`: a pilot of
// kAdaptivePilotDirections, then doubling rounds (256, 512, ...) while the vertex's F_sky error
// estimate is above the target, never more than `directions` in all: `directions` is the MAXIMUM per vertex,
// not the average (the average is what the scene needs, printed by `uvdose viewfactors`).
enum class Estimator { adaptive, fixed };

struct SkySampling {
  Estimator estimator = Estimator::fixed;
  int directions = 256;       // fixed: per vertex; adaptive: the most per vertex
  double target_error = 0.0;  // adaptive: per-vertex target error of F_sky; 0: adaptive_target_error(directions)
  // 0: every vertex's Owen scramble as always (the bits, and the cache entries, of every earlier
  // run). Another value mixes into each vertex's scramble seed: an independent randomisation of the
  // same estimator (same N, same error statistics), which the uncertainty Monte Carlo
  // (`expose --uncertainty-runs`) draws per run to sample the view-factor term.
  std::uint64_t scramble_seed = 0;
};

// The 32 bits a nonzero scramble seed XORs into each vertex's scramble input (splitmix64's
// finaliser, folded); never 0, so no nonzero seed repeats seed 0's directions.
constexpr std::uint32_t scramble_salt(std::uint64_t scramble_seed) {
  if (scramble_seed == 0) return 0;
  std::uint64_t z = scramble_seed + 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  const auto salt = static_cast<std::uint32_t>(z ^ (z >> 32));
  return salt ? salt : 1u;
}

// The pilot every vertex gets under `adaptive`. Measured on the MakeHuman body (docs/performance.md):
// with 64 the vertices whose first estimates agree by chance or whose pilot misses a small occluder
// (a finger, an ear rim) left a maximum error of 0.06 at any budget; 128 brings it to the fixed
// estimator's at the same time, 256 costs as much as the fixed estimator.
inline constexpr int kAdaptivePilotDirections = 128;

// The per-vertex target error that `--directions N` implies when no `--error` is given: about the
// error the fixed estimator leaves at a partly blocked vertex with N directions (the fixed
// estimator's RMS on the body, 0.0027 at N = 512, falls as N^-3/4; a partly blocked vertex's error is
// about twice the RMS over all vertices). On the body the RMS F_sky it gives is about 0.7 x target.
inline double adaptive_target_error(int directions) {
  return 2.0 * 0.0027 * std::pow(512.0 / std::max(directions, 1), 0.75);
}

// The target error the adaptive estimator uses for `s` (its own or the one derived from directions).
inline double effective_target_error(const SkySampling& s) {
  return s.target_error > 0 ? s.target_error : adaptive_target_error(s.directions);
}

}  // namespace uvdose::visibility
