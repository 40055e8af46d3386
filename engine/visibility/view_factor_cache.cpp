// View-factor cache files: "UVDVF1\0\0", key (2 x u64), vertex count (u64), then f_sky and f_gnd (float32).
#include "engine/visibility/view_factor_cache.hpp"

#include <spdlog/spdlog.h>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <thread>
#include <unistd.h>

#include "engine/visibility/ray_origins.hpp"
#include "engine/visibility/sampling.hpp"

namespace uvdose::visibility {
namespace {

constexpr char kMagic[8] = {'U', 'V', 'D', 'V', 'F', '1', 0, 0};

// Two FNV-1a 64-bit streams with different offset bases: a 128-bit content key.
struct Hasher {
  std::uint64_t a = 1469598103934665603ull, b = 0x84222325cbf29ce4ull;
  void bytes(const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) {
      a = (a ^ c[i]) * 1099511628211ull;
      b = (b ^ c[i]) * 0x100000001b3ull;
      b ^= b >> 29;
    }
  }
  template <class T>
  void value(const T& v) { bytes(&v, sizeof v); }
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

std::string CacheKey::hex() const {
  char buf[33];
  std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(hi), static_cast<unsigned long long>(lo));
  return buf;
}

CacheKey view_factor_key(const geometry::Mesh& body, std::span<const geometry::Mesh* const> occluders,
                         int directions) {
  Hasher h;
  h.value(kSamplerVersion);
  h.value(kRayOriginVersion);
  h.value(directions);
  h.mesh(body);
  h.value(std::uint64_t(occluders.size()));
  for (const auto* m : occluders) h.mesh(*m);
  return {h.a, h.b};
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
  in.read(reinterpret_cast<char*>(vf.f_sky.data()), std::streamsize(n * sizeof(float)));
  in.read(reinterpret_cast<char*>(vf.f_gnd.data()), std::streamsize(n * sizeof(float)));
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
  const std::string final_path = path_for(dir, key);
  // A name of this call alone: threads of one process (and processes sharing the cache) never
  // write into each other's temporary file, so each rename moves a whole entry into place.
  static std::atomic<std::uint64_t> counter{0};
  const std::string tmp = final_path + ".tmp" + std::to_string(::getpid()) + "." +
                          std::to_string(std::hash<std::thread::id>{}(std::this_thread::get_id())) + "." +
                          std::to_string(counter.fetch_add(1));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return make_error(tmp + ": cannot open for writing");
    const std::uint64_t n = vf.f_sky.size();
    out.write(kMagic, 8);
    out.write(reinterpret_cast<const char*>(&key.hi), 8);
    out.write(reinterpret_cast<const char*>(&key.lo), 8);
    out.write(reinterpret_cast<const char*>(&n), 8);
    out.write(reinterpret_cast<const char*>(vf.f_sky.data()), std::streamsize(n * sizeof(float)));
    out.write(reinterpret_cast<const char*>(vf.f_gnd.data()), std::streamsize(n * sizeof(float)));
    out.close();
    if (!out) return make_error(tmp + ": write failed");
  }
  std::filesystem::rename(tmp, final_path, ec);
  if (ec) return make_error(final_path + ": cannot move the cache entry into place: " + ec.message());
  return Ok{};
}

}  // namespace uvdose::visibility
