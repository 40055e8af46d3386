// The view factors' scramble seed (SkySampling::scramble_seed): seed 0 keeps the bits and cache key
// of the sampler before the seed existed; other seeds are independent draws of the same estimator,
// each within its error of the converged answer, thread-count invariant, each in its own cache entry.
#include <gtest/gtest.h>

#include <stdlib.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <set>

#include "engine/visibility/embree_scene.hpp"
#include "engine/visibility/ray_origins.hpp"
#include "engine/visibility/view_factor_cache.hpp"
#include "engine/visibility/view_factors.hpp"
#include "tests/engine/geometry/test_meshes.hpp"

namespace uvdose::visibility {
namespace {

using geometry::Mesh;
namespace gt = geometry::testing;

// FNV-1a over the bits of f_sky, f_gnd and the zenith moment, in that order.
std::uint64_t digest(const ViewFactors& vf) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (const auto* a : {&vf.f_sky, &vf.f_gnd, &vf.sky_zenith_moment}) {
    const auto* p = reinterpret_cast<const unsigned char*>(a->data());
    for (std::size_t i = 0; i < a->size() * sizeof(float); ++i) h = (h ^ p[i]) * 0x100000001b3ull;
  }
  return h;
}

// A sphere above a post: the post shades the sphere's underside and the sphere the post's top, so
// many vertices are partly blocked (an unobstructed one is exact whatever the seed: horizon split).
struct PostScene {
  Mesh both;
  std::shared_ptr<EmbreeDevice> device = EmbreeDevice::create(2).value();
  std::unique_ptr<RayScene> scene;
  std::vector<geometry::Vec3f> origins;
  PostScene() {
    both = gt::icosphere(2, 0.5, {0, 0, 1});
    geometry::append(both, gt::tube(0.2, 0.0, 0.45, 32, 4));
    std::vector<const Mesh*> meshes{&both};
    scene = RayScene::build(device, meshes).value();
    origins = ray_origins(both);
  }
  ViewFactors factors(const SkySampling& s, int threads = 2) const {
    return compute_view_factors(scene->get(), both, s, origins, threads);
  }
};

SkySampling fixed(int n, std::uint64_t seed) { return SkySampling{Estimator::fixed, n, 0.0, seed}; }

TEST(ViewFactorSeed, SeedZeroGivesTheBitsAndCacheKeyOfTheSamplerBeforeTheSeed) {
  // Pinned from the sampler at 1ce0b80 (before the seed existed; /tmp probe linked against that
  // build's libraries): 322 vertices, fixed 64 and adaptive 1024 directions, 2 threads.
  const PostScene sc;
  ASSERT_EQ(sc.both.vertex_count(), 322u);
  EXPECT_EQ(digest(sc.factors(fixed(64, 0))), 0x58b81460577e53a5ull);
  EXPECT_EQ(digest(sc.factors(SkySampling{Estimator::adaptive, 1024, 0.0, 0})), 0xf167631858e47892ull);
  // Existing cache entries stay valid: seed 0's keys are those written before.
  EXPECT_EQ(view_factor_key(sc.both, {}, fixed(64, 0)).hex(), "6e1cee07ec023e21b73091bd8249147c");
  EXPECT_EQ(view_factor_key(sc.both, {}, SkySampling{Estimator::adaptive, 1024, 0.0, 0}).hex(),
            "ed9658a28ac63b27acf7918c4e0879b6");
  EXPECT_EQ(view_factor_key(sc.both, {}, 64), view_factor_key(sc.both, {}, fixed(64, 0)));
}

TEST(ViewFactorSeed, TwoSeedsDifferButEachIsWithinTheEstimatorsErrorOfTheConvergedAnswer) {
  const PostScene sc;
  const int n = 128;
  const ViewFactors reference = sc.factors(fixed(16384, 0));
  const ViewFactors a = sc.factors(fixed(n, 1)), b = sc.factors(fixed(n, 2)), today = sc.factors(fixed(n, 0));
  std::size_t differ = 0, partly_blocked = 0;
  double sq_a = 0, sq_b = 0, sq_today = 0;
  for (std::size_t i = 0; i < reference.f_sky.size(); ++i) {
    differ += a.f_sky[i] != b.f_sky[i];
    const double p = reference.f_sky[i] + reference.f_gnd[i];  // the free share of the hemisphere
    if (p > 0.02 && p < 0.98) ++partly_blocked;
    // Owen-scrambled (0,m,2)-nets: variance at most e p (1 - p) / N (Owen 1997); 6 sigma per vertex.
    const double tolerance = 6.0 * std::sqrt(std::numbers::e * std::max(p * (1 - p), 1.0 / n) / n);
    ASSERT_NEAR(a.f_sky[i], reference.f_sky[i], tolerance) << "seed 1, vertex " << i;
    ASSERT_NEAR(b.f_sky[i], reference.f_sky[i], tolerance) << "seed 2, vertex " << i;
    ASSERT_NEAR(a.f_gnd[i], reference.f_gnd[i], tolerance) << "seed 1, vertex " << i;
    sq_a += std::pow(a.f_sky[i] - reference.f_sky[i], 2);
    sq_b += std::pow(b.f_sky[i] - reference.f_sky[i], 2);
    sq_today += std::pow(today.f_sky[i] - reference.f_sky[i], 2);
  }
  ASSERT_GT(partly_blocked, 50u);
  // Every partly blocked vertex is re-drawn (an unobstructed one is exact under any seed).
  EXPECT_GT(differ, partly_blocked * 8 / 10);
  // The same estimator: a seed's RMS error is today's within the spread of an RMS over ~100 vertices.
  const double rms_today = std::sqrt(sq_today), rms_a = std::sqrt(sq_a), rms_b = std::sqrt(sq_b);
  EXPECT_GT(rms_a, 0.6 * rms_today);
  EXPECT_LT(rms_a, 1.0 / 0.6 * rms_today);
  EXPECT_GT(rms_b, 0.6 * rms_today);
  EXPECT_LT(rms_b, 1.0 / 0.6 * rms_today);
}

TEST(ViewFactorSeed, ManySeedsAverageToTheConvergedAnswer) {
  // Independent randomisations: the mean over S seeds has 1/sqrt(S) of one seed's error (a seed that
  // only permuted the same directions, or reused one seed's scramble, would not shrink it).
  const PostScene sc;
  const ViewFactors reference = sc.factors(fixed(16384, 0));
  const int seeds = 16, n = 64;
  std::vector<double> mean(reference.f_sky.size(), 0.0);
  double single_sq = 0;
  for (int s = 1; s <= seeds; ++s) {
    const ViewFactors vf = sc.factors(fixed(n, std::uint64_t(s) * 0x9E3779B97F4A7C15ull));
    for (std::size_t i = 0; i < mean.size(); ++i) {
      mean[i] += vf.f_sky[i] / seeds;
      single_sq += std::pow(vf.f_sky[i] - reference.f_sky[i], 2) / seeds;
    }
  }
  double mean_sq = 0;
  for (std::size_t i = 0; i < mean.size(); ++i) mean_sq += std::pow(mean[i] - reference.f_sky[i], 2);
  // Expected ratio 1/sqrt(16) = 0.25 (plus the reference's own small error).
  EXPECT_LT(std::sqrt(mean_sq / single_sq), 0.4);
}

TEST(ViewFactorSeed, ANonzeroSeedGivesTheSameBitsOnEveryThreadCount) {
  const PostScene sc;
  for (const SkySampling& s : {fixed(128, 77), SkySampling{Estimator::adaptive, 1024, 0.0, 77}}) {
    SCOPED_TRACE(s.estimator == Estimator::fixed ? "fixed" : "adaptive");
    const ViewFactors one = sc.factors(s, 1), four = sc.factors(s, 4), again = sc.factors(s, 2);
    EXPECT_EQ(digest(one), digest(four));
    EXPECT_EQ(digest(one), digest(again));
    EXPECT_NE(digest(one), digest(sc.factors(SkySampling{s.estimator, s.directions, 0.0, 0}, 2)));
  }
}

TEST(ViewFactorSeed, EverySeedHasItsOwnCacheKeyAndSalt) {
  const Mesh body = gt::icosphere(1, 0.5, {0, 0, 1});
  std::set<std::string> keys;
  std::set<std::uint32_t> salts;
  for (const std::uint64_t seed : {0ull, 1ull, 2ull, 3ull, 0xffffffffull, 0x100000000ull, 0x100000001ull, ~0ull, ~0ull - 1}) {
    EXPECT_TRUE(keys.insert(view_factor_key(body, {}, fixed(256, seed)).hex()).second) << seed;
    EXPECT_TRUE(keys.insert(view_factor_key(body, {}, SkySampling{Estimator::adaptive, 256, 0.0, seed}).hex()).second) << seed;
    const std::uint32_t salt = scramble_salt(seed);
    EXPECT_EQ(salt == 0, seed == 0) << seed;  // no nonzero seed falls back on seed 0's directions
    EXPECT_TRUE(salts.insert(salt).second) << seed;
  }
}

TEST(ViewFactorSeed, ASeedNeverReadsAnotherSeedsCacheEntry) {
  char name[] = "/tmp/uvdose_vfseed_XXXXXX";
  ASSERT_NE(::mkdtemp(name), nullptr);
  const std::string dir = name;
  const Mesh body = gt::icosphere(1, 0.5, {0, 0, 1});
  ViewFactors vf{std::vector<float>(body.vertex_count(), 0.25f), std::vector<float>(body.vertex_count(), 0.5f),
                 std::vector<float>(body.vertex_count(), 0.125f)};
  ASSERT_TRUE(store_cached_view_factors(dir, view_factor_key(body, {}, fixed(256, 5)), vf));
  EXPECT_TRUE(load_cached_view_factors(dir, view_factor_key(body, {}, fixed(256, 5)), body.vertex_count()).has_value());
  EXPECT_FALSE(load_cached_view_factors(dir, view_factor_key(body, {}, fixed(256, 0)), body.vertex_count()).has_value());
  EXPECT_FALSE(load_cached_view_factors(dir, view_factor_key(body, {}, fixed(256, 6)), body.vertex_count()).has_value());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace uvdose::visibility
