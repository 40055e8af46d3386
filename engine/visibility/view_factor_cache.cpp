// View-factor cache files: "UVDVF2\0\0", key (2 x u64), vertex count (u64), then f_sky, f_gnd and the
// sky's zenith moment (float32). Format 1 (no moment) is not read: its key differs, so it is a miss.
#include "engine/visibility/view_factor_cache.hpp"

#include <spdlog/spdlog.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "common/atomic_file.hpp"
#include "common/content_hash.hpp"
#include "engine/visibility/ray_origins.hpp"
#include "engine/visibility/sampling.hpp"

namespace uvdose::visibility {
namespace {

constexpr char kMagic[8] = {'U', 'V', 'D', 'V', 'F', '2', 0, 0};
// In the key, so that an entry of another format is never looked up (format 2 added the zenith moment).
constexpr std::uint32_t kCacheFormatVersion = 2;
// Hashed after the direction count by adaptive entries only ("ADPT"), with the stop rule's version.
constexpr std::uint32_t kAdaptiveKeyTag = 0x54504441u;
constexpr std::uint32_t kAdaptiveVersion = 1;
// Hashed by entries of a nonzero scramble seed only ("SEED", then the seed): seed 0's key is the
// one of every entry written before the seed existed, and no seed finds another seed's entry.
constexpr std::uint32_t kScrambleSeedKeyTag = 0x44454553u;
// Hashed by entries whose ground side takes fewer directions than the sky ("GRND", then how many).
constexpr std::uint32_t kGroundDirectionsKeyTag = 0x444e5247u;

// The project's content hash (common/content_hash.hpp), with the mesh's arrays in a fixed order.
struct Hasher : ContentHash {
  void mesh(const geometry::Mesh& m) {
    value(std::uint64_t(m.vertex_count()));
    bytes(m.positions_m.data(), m.positions_m.size() * sizeof(geometry::Vec3f));
    value(m.frame_origin_m);
    bytes(m.normals.data(), m.normals.size() * sizeof(geometry::Vec3f));
    value(std::uint64_t(m.triangles.size()));
    bytes(m.triangles.data(), m.triangles.size() * sizeof(m.triangles[0]));
  }
};

std::string path_for(const std::string& dir, const CacheKey& key) {
  return (std::filesystem::path(dir) / ("vf-" + key.hex() + ".bin")).string();
}

}  // namespace

std::string CacheKey::hex() const { return hash_hex(hi, lo); }

CacheKey view_factor_key(const geometry::Mesh& body, std::span<const geometry::Mesh* const> occluders,
                         int directions) {
  SkySampling fixed;
  fixed.estimator = Estimator::fixed;
  fixed.directions = directions;
  return view_factor_key(body, occluders, fixed);
}

CacheKey view_factor_key(const geometry::Mesh& body, std::span<const geometry::Mesh* const> occluders,
                         const SkySampling& sampling) {
  Hasher h;
  h.value(kCacheFormatVersion);
  h.value(kSamplerVersion);
  h.value(kRayOriginVersion);
  h.value(sampling.directions);
  if (sampling.estimator == Estimator::adaptive) {
    h.value(kAdaptiveKeyTag);
    h.value(kAdaptiveVersion);
    h.value(effective_target_error(sampling));
  }
  if (sampling.scramble_seed != 0) {
    h.value(kScrambleSeedKeyTag);
    h.value(sampling.scramble_seed);
  }
  // A ground side of all directions keeps the key of every earlier run.
  if (const std::uint32_t ground = ground_directions_of(sampling); ground < std::uint32_t(std::max(sampling.directions, 1))) {
    h.value(kGroundDirectionsKeyTag);
    h.value(ground);
  }
  h.mesh(body);
  h.value(std::uint64_t(occluders.size()));
  for (const auto* m : occluders) h.mesh(*m);
  return {h.hi(), h.lo()};
}

std::optional<ViewFactors> load_cached_view_factors(const std::string& dir, const CacheKey& key,
                                                    std::size_t vertex_count) {
  std::ifstream in(path_for(dir, key), std::ios::binary);
  if (!in) return std::nullopt;
  char magic[8];
  std::uint64_t hi = 0, lo = 0, n = 0;
  in.read(magic, 8);
  in.read(reinterpret_cast<char*>(&hi), 8);
  in.read(reinterpret_cast<char*>(&lo), 8);
  in.read(reinterpret_cast<char*>(&n), 8);
  if (!in || std::memcmp(magic, kMagic, 8) != 0 || hi != key.hi || lo != key.lo || n != vertex_count) {
    spdlog::warn("view-factor cache {}: unreadable or mismatched entry, recomputing", path_for(dir, key));
    return std::nullopt;
  }
  ViewFactors vf;
  vf.f_sky.resize(n);
  vf.f_gnd.resize(n);
  vf.sky_zenith_moment.resize(n);
  in.read(reinterpret_cast<char*>(vf.f_sky.data()), std::streamsize(n * sizeof(float)));
  in.read(reinterpret_cast<char*>(vf.f_gnd.data()), std::streamsize(n * sizeof(float)));
  in.read(reinterpret_cast<char*>(vf.sky_zenith_moment.data()), std::streamsize(n * sizeof(float)));
  if (!in || in.peek() != std::char_traits<char>::eof()) {
    spdlog::warn("view-factor cache {}: truncated entry, recomputing", path_for(dir, key));
    return std::nullopt;
  }
  return vf;
}

Status store_cached_view_factors(const std::string& dir, const CacheKey& key, const ViewFactors& vf) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return make_error(dir + ": cannot create the view-factor cache directory: " + ec.message());
  // Whole entries only, even with many processes of a cluster writing the same key into a shared
  // directory: each writes its own temporary file, flushes it and renames it into place.
  const std::uint64_t n = vf.f_sky.size();
  if (vf.f_gnd.size() != n || vf.sky_zenith_moment.size() != n)
    return make_error("view-factor cache: f_sky, f_gnd and the zenith moment differ in length");
  std::string bytes;
  bytes.reserve(32 + 3 * n * sizeof(float));
  auto append = [&](const void* p, std::size_t size) { bytes.append(static_cast<const char*>(p), size); };
  append(kMagic, 8);
  append(&key.hi, 8);
  append(&key.lo, 8);
  append(&n, 8);
  append(vf.f_sky.data(), n * sizeof(float));
  append(vf.f_gnd.data(), n * sizeof(float));
  append(vf.sky_zenith_moment.data(), n * sizeof(float));
  if (auto s = write_file_atomically(path_for(dir, key), bytes); !s)
    return make_error("view-factor cache: " + s.message());
  return Ok{};
}

}  // namespace uvdose::visibility
