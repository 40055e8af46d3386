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
  // How many of a vertex's directions the ground side takes: the descending directions among the
  // first `ground_directions` of its sequence are cast, later descending ones are not (the rising
  // ones all are). 0 or >= directions: all, the estimator of every earlier run. A scrambled Sobol
  // prefix is itself a stratified set, so F_gnd is then the estimate of ground_directions rays and
  // F_sky and the zenith moment are, to the bit, those of all: the sky takes the rays the dose needs
  // most (ground_directions_for).
  int ground_directions = 0;
};

// How many directions the ground side needs for a dose on ground of erythemal albedo `albedo`: the
// allocation between the two sides that minimises the view factors' share of the dose error per
// unit of run time (Neyman's allocation of a stratified sample). A zone's diffuse term is
// E_d F_sky, its reflected one E_r F_gnd with E_r = albedo G and E_d = f G, f the dose-weighted
// diffuse fraction of erythemal UV (0.55 in a clear simulated year at Payerne, 0.59 at cloudiness
// 0.3: the clear one, the larger ground share, is taken). Each side's error falls as n^-3/4 and a
// direction costs 0.35 of a cast ray to write and 0.65 to cast (docs/performance.md, "Hemisphere
// rays"): a sky direction past the ground's prefix costs 0.35 + 0.65/2 (half of them rise), a
// ground one 0.65/2. Equal marginal error per cost gives
//   ground / directions = (2.08 (E_r/E_d)^2)^(2/5) = 1.34 (albedo / f)^0.8,
// taken at the nearest power of two (the optimum is flat: within sqrt 2 of it costs < 3 %), at
// least 1/16 of the directions and 16 directions, at most all. Grass (0.03): 1/8; water, sand
// (0.05-0.15): 1/4; 0.2: 1/2; snow and anything from 0.3: all.
inline constexpr double kDoseWeightedDiffuseFraction = 0.55;
inline int ground_directions_for(int directions, double albedo) {
  const int all = std::max(directions, 1);
  if (!(albedo > 0)) return std::min(all, 16);
  const double share = 1.34 * std::pow(albedo / kDoseWeightedDiffuseFraction, 0.8);
  if (share >= 1) return all;
  const double power = std::exp2(std::max(-4.0, std::round(std::log2(share))));
  return std::min(all, std::max(16, int(std::lround(all * power))));
}

// The ground side's directions a pass with `directions` casts (SkySampling::ground_directions).
inline std::uint32_t ground_directions_of(const SkySampling& s) {
  const auto all = std::uint32_t(std::max(s.directions, 1));
  return s.ground_directions > 0 ? std::min(all, std::uint32_t(s.ground_directions)) : all;
}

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
