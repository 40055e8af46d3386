// The view-factor cache on real files in a temp dir: bit-exact round trips, a key that changes with
// every input it names, damaged entries refused rather than trusted, and concurrent writers.
#include <gtest/gtest.h>

#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <thread>
#include <vector>

#include "engine/visibility/view_factor_cache.hpp"
#include "tests/common/child_processes.hpp"
#include "tests/engine/geometry/test_meshes.hpp"

namespace uvdose::visibility {
namespace {

namespace fs = std::filesystem;
namespace gt = geometry::testing;
using geometry::Mesh;
using geometry::Vec3;

// A fresh directory under /tmp, removed with everything in it when the test ends.
class TempDir {
 public:
  TempDir() {
    char name[] = "/tmp/uvdose_vfcache_XXXXXX";
    if (::mkdtemp(name)) path_ = name;
  }
  ~TempDir() {
    std::error_code ec;
    if (!path_.empty()) fs::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// Factors whose bits a lossy store would change: signed zero, a denormal, the float extremes, a NaN
// with a payload, infinities and values that are not exactly representable in decimal.
ViewFactors awkward_factors(std::size_t n) {
  ViewFactors vf;
  const float specials[] = {0.0f, -0.0f, std::numeric_limits<float>::denorm_min(), std::numeric_limits<float>::min(),
                            std::numeric_limits<float>::max(), std::bit_cast<float>(0x7fc01234u),
                            std::numeric_limits<float>::infinity(), 1.0f / 3.0f, 0.1f, 1.0f};
  for (std::size_t i = 0; i < n; ++i) {
    vf.f_sky.push_back(specials[i % std::size(specials)] + (i >= std::size(specials) ? float(i) * 1e-3f : 0.0f));
    vf.f_gnd.push_back(std::bit_cast<float>(std::uint32_t(0x3f000000u + 7919u * i)));  // 0.5 and upwards, every bit
    vf.sky_zenith_moment.push_back(std::bit_cast<float>(std::uint32_t(0x3e800000u + 104729u * i)));
  }
  return vf;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

std::string entry_path(const std::string& dir, const CacheKey& key) {
  return (fs::path(dir) / ("vf-" + key.hex() + ".bin")).string();
}

std::vector<char> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void write_bytes(const std::string& path, const std::vector<char>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
}

CacheKey key_of(const Mesh& body, std::initializer_list<const Mesh*> occluders, int directions = 256) {
  std::vector<const Mesh*> occ(occluders);
  return view_factor_key(body, occ, directions);
}

TEST(ViewFactorCache, StoreThenLoadIsBitExact) {
  TempDir dir;
  ASSERT_FALSE(dir.path().empty());
  const Mesh body = gt::icosphere(2, 0.5, {0, 0, 1});
  const CacheKey key = key_of(body, {});
  const ViewFactors vf = awkward_factors(body.vertex_count());
  ASSERT_TRUE(store_cached_view_factors(dir.path(), key, vf));
  const auto back = load_cached_view_factors(dir.path(), key, body.vertex_count());
  ASSERT_TRUE(back.has_value());
  EXPECT_TRUE(same_bits(back->f_sky, vf.f_sky));
  EXPECT_TRUE(same_bits(back->f_gnd, vf.f_gnd));
  EXPECT_TRUE(same_bits(back->sky_zenith_moment, vf.sky_zenith_moment));
}

TEST(ViewFactorCache, FileLayoutIsHeaderThenSkyThenGroundThenZenithMoment) {
  // The layout the .cpp documents: "UVDVF2\0\0", key hi and lo, vertex count (u64), f_sky, f_gnd, M.
  TempDir dir;
  const CacheKey key{0x0123456789abcdefull, 0xfedcba9876543210ull};
  ViewFactors vf{{0.25f, 0.5f, 0.75f}, {0.125f, 0.0625f, 1.0f}, {0.2f, 0.3f, 0.4f}};
  ASSERT_TRUE(store_cached_view_factors(dir.path(), key, vf));
  const auto bytes = read_bytes(entry_path(dir.path(), key));
  ASSERT_EQ(bytes.size(), 8u + 16u + 8u + 3u * 3u * sizeof(float));
  EXPECT_EQ(std::memcmp(bytes.data(), "UVDVF2\0\0", 8), 0);
  std::uint64_t hi, lo, n;
  std::memcpy(&hi, bytes.data() + 8, 8);
  std::memcpy(&lo, bytes.data() + 16, 8);
  std::memcpy(&n, bytes.data() + 24, 8);
  EXPECT_EQ(hi, key.hi);
  EXPECT_EQ(lo, key.lo);
  EXPECT_EQ(n, 3u);
  float f[9];
  std::memcpy(f, bytes.data() + 32, sizeof f);
  EXPECT_EQ(f[0], 0.25f);
  EXPECT_EQ(f[2], 0.75f);
  EXPECT_EQ(f[3], 0.125f);
  EXPECT_EQ(f[5], 1.0f);
  EXPECT_EQ(f[6], 0.2f);
  EXPECT_EQ(f[8], 0.4f);
}

TEST(ViewFactorCache, KeyHexIsHiThenLoAsThirtyTwoLowercaseDigits) {
  EXPECT_EQ((CacheKey{0x0123456789abcdefull, 0x0000000000000001ull}.hex()), "0123456789abcdef0000000000000001");
  EXPECT_EQ((CacheKey{0, 0}.hex()), std::string(32, '0'));
  EXPECT_EQ((CacheKey{~0ull, ~0ull}.hex()), std::string(32, 'f'));
}

TEST(ViewFactorCache, KeyIsDeterministicAndIgnoresAreasAndZones) {
  const Mesh body = gt::icosphere(2, 0.5, {0, 0, 1});
  const Mesh hat = gt::tube(0.3, 1.4, 1.6, 16, 2);
  EXPECT_EQ(key_of(body, {&hat}), key_of(body, {&hat}));
  Mesh copy = body;  // an equal mesh at another address
  EXPECT_EQ(key_of(copy, {&hat}), key_of(body, {&hat}));
  // Areas and zones are not inputs of the view factors: the key names positions, normals, triangles.
  copy.vertex_area_m2[0] *= 2;
  copy.zone_names = {"elsewhere"};
  EXPECT_EQ(key_of(copy, {&hat}), key_of(body, {&hat}));
}

TEST(ViewFactorCache, EveryInputChangesTheKey) {
  const Mesh body = gt::icosphere(2, 0.5, {0, 0, 1});
  const Mesh hat = gt::tube(0.3, 1.4, 1.6, 16, 2);
  const Mesh wall = gt::tilted_plane(2.0, 2, 90, {0, 2, 1});
  const CacheKey base = key_of(body, {&hat});

  std::set<std::string> keys{base.hex()};
  auto expect_new = [&](const CacheKey& k, const char* what) {
    EXPECT_NE(k, base) << what;
    EXPECT_TRUE(keys.insert(k.hex()).second) << what << " collides with another variant";
  };
  Mesh moved = body;
  moved.positions_m[7][2] = std::nextafter(moved.positions_m[7][2], 2.0f);  // one ulp of one coordinate
  expect_new(key_of(moved, {&hat}), "a position moved by one ulp");
  Mesh turned = body;
  turned.normals[3][0] = -turned.normals[3][0];
  expect_new(key_of(turned, {&hat}), "a normal");
  Mesh rewound = body;
  std::swap(rewound.triangles[0][1], rewound.triangles[0][2]);
  expect_new(key_of(rewound, {&hat}), "a triangle's winding");
  Mesh fewer = body;
  fewer.triangles.pop_back();
  expect_new(key_of(fewer, {&hat}), "a triangle fewer");
  expect_new(key_of(body, {}), "no occluder");
  expect_new(key_of(body, {&hat, &wall}), "one occluder more");
  expect_new(key_of(body, {&wall}), "another occluder");
  Mesh hat_moved = hat;
  hat_moved.positions_m[0][0] += 1e-3f;
  expect_new(key_of(body, {&hat_moved}), "the occluder moved");
  expect_new(key_of(body, {&hat}, 257), "directions");
  // The estimator: an entry of the fixed estimator is never read as adaptive, nor one target as another.
  std::vector<const Mesh*> with_hat{&hat};
  expect_new(view_factor_key(body, with_hat, SkySampling{Estimator::adaptive, 256, 0.0}), "the adaptive estimator");
  expect_new(view_factor_key(body, with_hat, SkySampling{Estimator::adaptive, 256, 0.001}), "the adaptive target error");
  expect_new(view_factor_key(body, with_hat, SkySampling{Estimator::adaptive, 257, 0.0}), "the adaptive budget");
  // The fixed estimator's key is the one before the adaptive estimator (entries written then are fixed).
  EXPECT_EQ(view_factor_key(body, with_hat, SkySampling{Estimator::fixed, 256, 0.0}), base);
  EXPECT_EQ(view_factor_key(body, with_hat, SkySampling{Estimator::fixed, 256, 0.5}), base) << "fixed ignores the target";
  // The ground side: on fewer directions another key; on all of them (0, or as many or more) the old one.
  expect_new(view_factor_key(body, with_hat, SkySampling{Estimator::fixed, 256, 0.0, 0, 32}), "a ground side of 32");
  expect_new(view_factor_key(body, with_hat, SkySampling{Estimator::fixed, 256, 0.0, 0, 64}), "a ground side of 64");
  EXPECT_EQ(view_factor_key(body, with_hat, SkySampling{Estimator::fixed, 256, 0.0, 0, 256}), base);
  EXPECT_EQ(view_factor_key(body, with_hat, SkySampling{Estimator::fixed, 256, 0.0, 0, 4096}), base);
  Mesh body_elsewhere = body;
  body_elsewhere.frame_origin_m[0] = 1000.0;  // the same local positions in another place
  expect_new(key_of(body_elsewhere, {&hat}), "the body's frame origin moved");
  // The occluder folded into the body is another scene layout, hence another key.
  Mesh merged = body;
  geometry::append(merged, hat);
  expect_new(key_of(merged, {}), "occluder merged into the body");
}

TEST(ViewFactorCache, AnotherKeyOrVertexCountIsAMiss) {
  TempDir dir;
  const Mesh body = gt::icosphere(1, 0.5, {0, 0, 1});
  const Mesh other = gt::icosphere(1, 0.5, {0, 0, 1.5});
  const CacheKey key = key_of(body, {}), other_key = key_of(other, {});
  ASSERT_TRUE(store_cached_view_factors(dir.path(), key, awkward_factors(body.vertex_count())));
  EXPECT_FALSE(load_cached_view_factors(dir.path(), other_key, other.vertex_count()).has_value());
  EXPECT_FALSE(load_cached_view_factors(dir.path(), key, body.vertex_count() + 1).has_value());
  EXPECT_FALSE(load_cached_view_factors(dir.path(), key, body.vertex_count() - 1).has_value());
  EXPECT_FALSE(load_cached_view_factors(dir.path() + "/absent", key, body.vertex_count()).has_value());
  EXPECT_TRUE(load_cached_view_factors(dir.path(), key, body.vertex_count()).has_value());
}

TEST(ViewFactorCache, DamagedOrForeignEntriesAreRefused) {
  TempDir dir;
  const CacheKey key{0x1111, 0x2222};
  const std::size_t n = 50;
  ASSERT_TRUE(store_cached_view_factors(dir.path(), key, awkward_factors(n)));
  const std::string path = entry_path(dir.path(), key);
  const auto good = read_bytes(path);
  ASSERT_EQ(good.size(), 32u + 3 * n * sizeof(float));

  auto refused = [&](std::vector<char> bytes, const char* what) {
    write_bytes(path, bytes);
    EXPECT_FALSE(load_cached_view_factors(dir.path(), key, n).has_value()) << what;
  };
  auto flip = [&](std::size_t at) {
    auto b = good;
    b[at] = char(b[at] ^ 0x01);
    return b;
  };
  refused(flip(0), "magic");
  refused(flip(5), "format version digit");
  refused(flip(8), "key hi");
  refused(flip(16 + 7), "key lo");
  refused(flip(24), "vertex count");
  refused({}, "empty file");
  refused({good.begin(), good.begin() + 20}, "cut inside the header");
  refused({good.begin(), good.begin() + 32}, "header only");
  refused({good.begin(), good.end() - 1}, "one byte short");
  refused({good.begin(), good.begin() + 32 + std::ptrdiff_t(n * sizeof(float))}, "f_gnd missing");
  refused({good.begin(), good.begin() + 32 + std::ptrdiff_t(2 * n * sizeof(float))}, "zenith moment missing (format 1)");
  auto longer = good;
  longer.push_back('x');
  refused(longer, "one trailing byte");
  // A foreign entry renamed under this key: a valid file, but for another key.
  ASSERT_TRUE(store_cached_view_factors(dir.path(), CacheKey{0x3333, 0x2222}, awkward_factors(n)));
  refused(read_bytes(entry_path(dir.path(), CacheKey{0x3333, 0x2222})), "another key's entry");

  write_bytes(path, good);  // and the intact bytes load again
  EXPECT_TRUE(load_cached_view_factors(dir.path(), key, n).has_value());
}

TEST(ViewFactorCache, StoreCreatesTheDirectoryAndLeavesNoTemporaryFile) {
  TempDir dir;
  const std::string nested = dir.path() + "/a/b/cache";
  const CacheKey key{42, 43};
  ASSERT_TRUE(store_cached_view_factors(nested, key, awkward_factors(10)));
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(nested)) names.push_back(e.path().filename().string());
  ASSERT_EQ(names.size(), 1u);
  EXPECT_EQ(names[0], "vf-" + key.hex() + ".bin");
  // Storing again replaces the entry in place: the newer factors win.
  ViewFactors newer{{0.5f}, {0.25f}, {0.125f}};
  ASSERT_TRUE(store_cached_view_factors(nested, key, newer));
  const auto back = load_cached_view_factors(nested, key, 1);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->f_sky, newer.f_sky);
  EXPECT_EQ(back->f_gnd, newer.f_gnd);
}

TEST(ViewFactorCache, StoreIntoAFileInsteadOfADirectoryIsAnErrorNamingIt) {
  TempDir dir;
  const std::string file = dir.path() + "/not_a_dir";
  write_bytes(file, {'x'});
  const auto s = store_cached_view_factors(file, CacheKey{1, 2}, awkward_factors(4));
  ASSERT_FALSE(s);
  EXPECT_NE(s.message().find(file), std::string::npos) << s.message();
  const auto deeper = store_cached_view_factors(file + "/sub", CacheKey{1, 2}, awkward_factors(4));
  ASSERT_FALSE(deeper);
  EXPECT_NE(deeper.message().find(file + "/sub"), std::string::npos) << deeper.message();
}

TEST(ViewFactorCache, ConcurrentWritersOfOneKeyAllSucceedAndReadersNeverMiss) {
  // Two PosedBody builds of the same body and occluders (two profiles, two threads) store the same
  // key. The header promises that readers never see half an entry; once one store has completed,
  // every load must find a whole entry, and every store must succeed.
  // (A temporary name shared by the threads of a process once made writers truncate each other's
  // file and all but the first rename fail with ENOENT: this test found it.)
  TempDir dir;
  const std::size_t n = 200'000;  // 1.6 MB per entry: long enough writes to overlap
  const CacheKey key{0xabc, 0xdef};
  const ViewFactors vf = awkward_factors(n);
  ASSERT_TRUE(store_cached_view_factors(dir.path(), key, vf));
  std::atomic<int> failed_stores{0}, misses{0}, writers_left{4};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      for (int i = 0; i < 40; ++i)
        if (!store_cached_view_factors(dir.path(), key, vf)) ++failed_stores;
      --writers_left;
    });
  threads.emplace_back([&] {
    while (writers_left.load() > 0) {
      auto got = load_cached_view_factors(dir.path(), key, n);
      if (!got || !same_bits(got->f_sky, vf.f_sky)) ++misses;
    }
  });
  for (auto& t : threads) t.join();
  EXPECT_EQ(failed_stores.load(), 0);
  EXPECT_EQ(misses.load(), 0);
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1u) << "temporary files left behind";
}

TEST(ViewFactorCache, ConcurrentProcessesOfOneKeyAllSucceedAndReadersNeverMiss) {
  // The campaign case (issue 16): array tasks on several nodes share one cache directory. Two
  // processes store the same key over and over while this one loads: every load is a whole entry.
  TempDir dir;
  const std::size_t n = 200'000;
  const CacheKey key{0x123, 0x456};
  const ViewFactors vf = awkward_factors(n);
  ASSERT_TRUE(store_cached_view_factors(dir.path(), key, vf));
  std::vector<pid_t> writers;
  for (int w = 0; w < 2; ++w) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      int failures = 0;
      for (int i = 0; i < 30; ++i) failures += !store_cached_view_factors(dir.path(), key, vf);
      ::_exit(failures == 0 ? 0 : 1);
    }
    writers.push_back(pid);
  }
  int misses = 0, loads = 0;
  const std::vector<int> exit_codes = uvdose::testing::check_while_children_run(writers, [&] {
    auto got = load_cached_view_factors(dir.path(), key, n);
    ++loads;
    if (!got || !same_bits(got->f_sky, vf.f_sky) || !same_bits(got->f_gnd, vf.f_gnd)) ++misses;
  });
  EXPECT_EQ(exit_codes, (std::vector<int>{0, 0})) << "a store failed in a writer process";
  EXPECT_GT(loads, 0);
  EXPECT_EQ(misses, 0);
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1u) << "temporary files left behind";
}

}  // namespace
}  // namespace uvdose::visibility
