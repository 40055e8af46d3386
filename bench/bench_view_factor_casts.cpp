// Hemisphere-ray casts (issue 28, item 2): the view factors' rays of one body, written once per
// vertex by the engine's own writer (visibility/hemisphere_rays.hpp) and cast through each Embree
// entry point (single rays, 1M streams of several sizes, 4/8/16 packets grouped along one vertex's
// sweep or across vertices, NM, 1Mp); each variant's F_sky, F_gnd and zenith moment must equal
// compute_view_factors' to the bit. Prints a markdown table: median, min and max ms per body.
#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/parallel.hpp"
#include "engine/geometry/makehuman_body.hpp"
#include "engine/visibility/embree_scene.hpp"
#include "engine/visibility/hemisphere_rays.hpp"
#include "engine/visibility/ray_origins.hpp"
#include "engine/visibility/view_factors.hpp"

namespace {

using namespace uvdose;
using namespace uvdose::visibility;
using Clock = std::chrono::steady_clock;

constexpr std::size_t kVertexChunk = 64;  // compute_view_factors' chunk of vertices per task

// Casts the rays of `group` vertices, `per_vertex` each, laid out vertex after vertex; occluded
// rays come back with tfar = -inf. One per thread (packets and pointer arrays are its scratch).
class Cast {
 public:
  virtual ~Cast() = default;
  virtual void cast(RTCScene scene, RTCIntersectContext& context, RTCRay* rays, std::size_t group,
                    std::size_t per_vertex) = 0;
};

struct Variant {
  std::string name;
  std::size_t group;  // vertices whose rays are written before one cast
  RTCIntersectContextFlags flags;
  std::function<std::unique_ptr<Cast>()> make;
};

class Single final : public Cast {
 public:
  void cast(RTCScene scene, RTCIntersectContext& context, RTCRay* rays, std::size_t group, std::size_t per_vertex) override {
    for (std::size_t j = 0; j < group * per_vertex; ++j) rtcOccluded1(scene, &context, &rays[j]);
  }
};

// rtcOccluded1M over consecutive runs of `stream` rays (across vertices when stream > per_vertex).
class Stream final : public Cast {
 public:
  explicit Stream(std::size_t stream) : stream_(stream) {}
  void cast(RTCScene scene, RTCIntersectContext& context, RTCRay* rays, std::size_t group, std::size_t per_vertex) override {
    const std::size_t total = group * per_vertex;
    for (std::size_t j = 0; j < total; j += stream_)
      rtcOccluded1M(scene, &context, &rays[j], unsigned(std::min(stream_, total - j)), sizeof(RTCRay));
  }

 private:
  std::size_t stream_;
};

// rtcOccluded1Mp over the group's rays interleaved: ray i of each vertex, then ray i + 1.
class InterleavedPointers final : public Cast {
 public:
  void cast(RTCScene scene, RTCIntersectContext& context, RTCRay* rays, std::size_t group, std::size_t per_vertex) override {
    pointers_.clear();
    for (std::size_t i = 0; i < per_vertex; ++i)
      for (std::size_t g = 0; g < group; ++g) pointers_.push_back(&rays[g * per_vertex + i]);
    rtcOccluded1Mp(scene, &context, pointers_.data(), unsigned(pointers_.size()));
  }

 private:
  std::vector<RTCRay*> pointers_;
};

// Another cast with flush-to-zero and denormals-are-zero set around it (Embree's verbose start-up
// warns that without them performance may suffer), the thread's previous modes restored after.
class FlushDenormals final : public Cast {
 public:
  explicit FlushDenormals(std::unique_ptr<Cast> inner) : inner_(std::move(inner)) {}
  void cast(RTCScene scene, RTCIntersectContext& context, RTCRay* rays, std::size_t group, std::size_t per_vertex) override {
    const unsigned ftz = _MM_GET_FLUSH_ZERO_MODE(), daz = _MM_GET_DENORMALS_ZERO_MODE();
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
    inner_->cast(scene, context, rays, group, per_vertex);
    _MM_SET_FLUSH_ZERO_MODE(ftz);
    _MM_SET_DENORMALS_ZERO_MODE(daz);
  }

 private:
  std::unique_ptr<Cast> inner_;
};

template <class Packet>
void put_lane(Packet& p, int lane, const RTCRay& r) {
  p.org_x[lane] = r.org_x, p.org_y[lane] = r.org_y, p.org_z[lane] = r.org_z, p.tnear[lane] = r.tnear;
  p.dir_x[lane] = r.dir_x, p.dir_y[lane] = r.dir_y, p.dir_z[lane] = r.dir_z, p.time[lane] = r.time;
  p.tfar[lane] = r.tfar, p.mask[lane] = r.mask, p.id[lane] = r.id, p.flags[lane] = r.flags;
}

template <int K>
struct PacketOf;
template <>
struct PacketOf<4> {
  using type = RTCRay4;
  static void occluded(const int* valid, RTCScene s, RTCIntersectContext* c, RTCRay4* p) { rtcOccluded4(valid, s, c, p); }
};
template <>
struct PacketOf<8> {
  using type = RTCRay8;
  static void occluded(const int* valid, RTCScene s, RTCIntersectContext* c, RTCRay8* p) { rtcOccluded8(valid, s, c, p); }
};
template <>
struct PacketOf<16> {
  using type = RTCRay16;
  static void occluded(const int* valid, RTCScene s, RTCIntersectContext* c, RTCRay16* p) { rtcOccluded16(valid, s, c, p); }
};

// Packets of K rays: `across` puts ray i of K consecutive vertices in one packet (their sweeps
// visit the disk in the same order, and neighbouring vertices have close origins and normals),
// otherwise K consecutive rays of one vertex's sweep. `stream_nm`: all the packets in one
// rtcOccludedNM call instead of one rtcOccludedK each.
template <int K>
class Packets final : public Cast {
 public:
  using P = typename PacketOf<K>::type;
  Packets(bool across, bool stream_nm) : across_(across), nm_(stream_nm) {}
  void cast(RTCScene scene, RTCIntersectContext& context, RTCRay* rays, std::size_t group, std::size_t per_vertex) override {
    // Lane l of packet p holds the ray at index_of(p, l) (or none).
    const std::size_t total = group * per_vertex;
    const std::size_t packets = across_ ? per_vertex * ((group + K - 1) / K) : (total + K - 1) / K;
    auto index_of = [&](std::size_t p, int l) -> std::size_t {
      if (!across_) return p * K + std::size_t(l);
      const std::size_t i = p % per_vertex, g = (p / per_vertex) * K + std::size_t(l);
      return g < group ? g * per_vertex + i : total;
    };
    if (packets_.size() < packets) packets_.resize(packets);
    alignas(64) int valid[K];
    for (std::size_t p = 0; p < packets; ++p) {
      for (int l = 0; l < K; ++l) {
        const std::size_t j = index_of(p, l);
        if (j < total) {
          put_lane(packets_[p], l, rays[j]);
          valid[l] = -1;
        } else {
          RTCRay idle{};
          idle.tnear = 1.0f, idle.tfar = 0.0f;  // inactive in a stream: tnear > tfar
          put_lane(packets_[p], l, idle);
          valid[l] = 0;
        }
      }
      if (!nm_) PacketOf<K>::occluded(valid, scene, &context, &packets_[p]);
    }
    if (nm_) rtcOccludedNM(scene, &context, reinterpret_cast<RTCRayN*>(packets_.data()), K, unsigned(packets), sizeof(P));
    for (std::size_t p = 0; p < packets; ++p)
      for (int l = 0; l < K; ++l)
        if (const std::size_t j = index_of(p, l); j < total) rays[j].tfar = packets_[p].tfar[l];
  }

 private:
  bool across_, nm_;
  // std::vector of over-aligned types allocates aligned storage in C++17 and later.
  std::vector<P> packets_;
};

// Writes every vertex's rays with the engine's writer, casts them with `variant` and counts them as
// the engine does: the fixed estimator with the exact horizon split. `cast_rays = false` writes and
// counts without casting (the cost of everything but the cast).
ViewFactors view_factors_by(const Variant& variant, RTCScene scene, const geometry::Mesh& mesh,
                            const std::vector<geometry::Vec3f>& origins, std::uint32_t directions, int threads,
                            bool cast_rays = true) {
  const std::size_t n = mesh.vertex_count();
  ViewFactors vf;
  vf.f_sky.assign(n, 0.0f);
  vf.f_gnd.assign(n, 0.0f);
  vf.sky_zenith_moment.assign(n, 0.0f);
  const SobolTable sobol(directions);
  parallel_for(n, threads, kVertexChunk, [&](std::size_t begin, std::size_t end) {
    HemisphereRayWriter writer(sobol);
    const std::unique_ptr<Cast> cast = variant.make();
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = variant.flags;
    std::vector<RTCRay> rays(variant.group * directions);
    std::vector<float> dir_z(variant.group * directions);
    std::vector<HemisphereTally> tally(variant.group);
    std::vector<HemisphereVertex> vertex;
    std::vector<std::size_t> index;
    auto flush = [&] {
      if (cast_rays) cast->cast(scene, context, rays.data(), vertex.size(), directions);
      for (std::size_t g = 0; g < vertex.size(); ++g) {
        count_outcomes(&rays[g * directions], &dir_z[g * directions], directions, tally[g]);
        const HemisphereEstimate e = estimate_of(tally[g], vertex[g].frame, HorizonSplit::exact);
        vf.f_sky[index[g]] = e.f_sky, vf.f_gnd[index[g]] = e.f_gnd, vf.sky_zenith_moment[index[g]] = e.moment;
      }
      vertex.clear(), index.clear();
    };
    for (std::size_t v = begin; v < end; ++v) {
      const HemisphereVertex hv = hemisphere_vertex(mesh, origins, v);
      if (hv.start.vertex_height_m < 0) {
        vf.f_gnd[v] = 1.0f;
        continue;
      }
      const std::size_t g = vertex.size();
      tally[g] = {};
      for (std::uint32_t i0 = 0; i0 < directions; i0 += std::uint32_t(kHemisphereBatch)) {
        const auto m = std::min<std::uint32_t>(std::uint32_t(kHemisphereBatch), directions - i0);
        writer.write(hv, i0, m, &rays[g * directions + i0], &dir_z[g * directions + i0], tally[g]);
      }
      vertex.push_back(hv), index.push_back(v);
      if (vertex.size() == variant.group) flush();
    }
    if (!vertex.empty()) flush();
  });
  return vf;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}
bool same_bits(const ViewFactors& a, const ViewFactors& b) {
  return same_bits(a.f_sky, b.f_sky) && same_bits(a.f_gnd, b.f_gnd) && same_bits(a.sky_zenith_moment, b.sky_zenith_moment);
}

struct Spread {
  double median, min, max;
};
Spread spread(std::vector<double> t) {
  std::sort(t.begin(), t.end());
  const std::size_t k = t.size();
  return {k % 2 ? t[k / 2] : (t[k / 2 - 1] + t[k / 2]) / 2, t.front(), t.back()};
}

template <int K>
Variant packets(bool across, bool nm) {
  std::string name = nm ? "rtcOccludedNM, N = " + std::to_string(K) : "rtcOccluded" + std::to_string(K);
  name += across ? ", ray i of " + std::to_string(K) + " consecutive vertices" : ", consecutive rays of one vertex's sweep";
  return {name, across ? std::size_t(K) : 1, RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT,
          [=] { return std::make_unique<Packets<K>>(across, nm); }};
}

}  // namespace

int main(int argc, char** argv) {
  // --directions N (the daemon's default, 256), --repetitions R (5), --threads T (2), --posture NAME,
  // --filter TEXT (only the variants whose name contains TEXT, besides the engine's pass).
  int directions = 256, repetitions = 5, threads = 2;
  std::string posture = "standing", filter;
  for (int i = 1; i + 1 < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--directions") directions = std::stoi(argv[++i]);
    else if (a == "--repetitions") repetitions = std::max(1, std::stoi(argv[++i]));
    else if (a == "--threads") threads = std::stoi(argv[++i]);
    else if (a == "--posture") posture = argv[++i];
    else if (a == "--filter") filter = argv[++i];
  }
  geometry::MakeHumanOptions mh;
  mh.posture = posture;
  const geometry::Mesh mesh = geometry::build_makehuman_body(mh).value().mesh;
  auto device = EmbreeDevice::create(threads).value();
  std::vector<const geometry::Mesh*> meshes{&mesh};
  auto scene = RayScene::build(device, meshes).value();
  const auto origins = ray_origins(mesh);
  const auto count = std::uint32_t(directions);
  const RTCDevice d = device->get();
  std::printf("MakeHuman %s, full resolution: %zu vertices, %zu triangles; N = %d directions, %d threads, %d repetitions\n",
              posture.c_str(), mesh.vertex_count(), mesh.triangles.size(), directions, threads, repetitions);
  std::printf("Embree %ld: native ray4 %ld, ray8 %ld, ray16 %ld, ray streams %ld\n\n",
              long(rtcGetDeviceProperty(d, RTC_DEVICE_PROPERTY_VERSION)),
              long(rtcGetDeviceProperty(d, RTC_DEVICE_PROPERTY_NATIVE_RAY4_SUPPORTED)),
              long(rtcGetDeviceProperty(d, RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED)),
              long(rtcGetDeviceProperty(d, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED)),
              long(rtcGetDeviceProperty(d, RTC_DEVICE_PROPERTY_RAY_STREAM_SUPPORTED)));

  const auto incoherent = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  auto stream = [&](std::size_t size, RTCIntersectContextFlags flags) {
    const std::size_t group = std::max<std::size_t>(1, size / count);
    std::string name = "rtcOccluded1M, " + std::to_string(size) + " rays per call";
    if (group > 1) name += " (" + std::to_string(group) + " vertices)";
    if (flags == RTC_INTERSECT_CONTEXT_FLAG_COHERENT) name += ", coherent flag";
    return Variant{name, group, flags, [size] { return std::make_unique<Stream>(size); }};
  };
  std::vector<Variant> variants{
      {"rtcOccluded1M, one vertex's batch (up to 256 rays) per call", 1, incoherent,
       [] { return std::make_unique<Stream>(kHemisphereBatch); }},
      {"rtcOccluded1, one ray per call", 1, incoherent, [] { return std::make_unique<Single>(); }},
      stream(32, incoherent),  // the adaptive estimator's first rounds are 32 rays each
      stream(64, incoherent),
      stream(1024, incoherent),
      stream(4096, incoherent),
      stream(16384, incoherent),
      stream(256, RTC_INTERSECT_CONTEXT_FLAG_COHERENT),
      {"rtcOccluded1M, one vertex's batch per call, flush-to-zero and denormals-are-zero", 1, incoherent,
       [] { return std::make_unique<FlushDenormals>(std::make_unique<Stream>(kHemisphereBatch)); }},
      {"rtcOccluded1, one ray per call, flush-to-zero and denormals-are-zero", 1, incoherent,
       [] { return std::make_unique<FlushDenormals>(std::make_unique<Single>()); }},
      packets<4>(false, false),
      packets<8>(false, false),
      packets<16>(false, false),
      packets<4>(true, false),
      packets<8>(true, false),
      packets<16>(true, false),
      packets<8>(false, true),
      packets<16>(false, true),
      packets<16>(true, true),
      {"rtcOccluded1Mp, ray i of 16 consecutive vertices", 16, incoherent,
       [] { return std::make_unique<InterleavedPointers>(); }},
  };

  if (!filter.empty())
    std::erase_if(variants, [&](const Variant& v) { return v.name.find(filter) == std::string::npos; });
  if (variants.empty()) {
    std::fprintf(stderr, "no variant matches --filter %s\n", filter.c_str());
    return 2;
  }

  // The engine's own pass is the reference of the bits; every variant must give them.
  const ViewFactors reference = compute_view_factors(scene->get(), mesh, directions, origins, threads);
  bool all_same = true;
  std::vector<bool> same(variants.size());
  for (std::size_t k = 0; k < variants.size(); ++k) {
    same[k] = same_bits(view_factors_by(variants[k], scene->get(), mesh, origins, count, threads), reference);
    all_same = all_same && same[k];
  }

  // Rounds over all variants, so that a slow spell of the shared machine hits each alike.
  // The adaptive estimator at the same N (its maximum per vertex): its rounds are the engine's own.
  const SkySampling adaptive{Estimator::adaptive, directions, 0.0};
  std::uint64_t adaptive_rays = 0;
  std::vector<std::vector<double>> ms(variants.size() + 3);
  for (int r = 0; r < repetitions; ++r) {
    auto time = [&](std::size_t slot, auto&& pass) {
      const auto t0 = Clock::now();
      pass();
      ms[slot].push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    };
    time(variants.size(), [&] { (void)compute_view_factors(scene->get(), mesh, directions, origins, threads); });
    time(variants.size() + 1, [&] {
      (void)view_factors_by(variants[0], scene->get(), mesh, origins, count, threads, /*cast_rays=*/false);
    });
    for (std::size_t k = 0; k < variants.size(); ++k)
      time(k, [&] { (void)view_factors_by(variants[k], scene->get(), mesh, origins, count, threads); });
    time(variants.size() + 2, [&] {
      (void)compute_view_factors(scene->get(), mesh, adaptive, origins, threads, nullptr, HorizonSplit::exact, &adaptive_rays);
    });
  }

  std::uint64_t rays = 0;
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v)
    rays += hemisphere_vertex(mesh, origins, v).start.vertex_height_m < 0 ? 0 : count;
  const Spread base = spread(ms[0]);
  std::printf("| cast | ms per body (median) | min | max | rays/s (median) | relative to the first | same bits |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---|\n");
  auto row = [&](const std::string& name, const std::vector<double>& t, const char* bits) {
    const Spread s = spread(t);
    std::printf("| %s | %.1f | %.1f | %.1f | %.3g | %.2f | %s |\n", name.c_str(), s.median, s.min, s.max,
                double(rays) / (s.median * 1e-3), s.median / base.median, bits);
  };
  row("compute_view_factors (the engine)", ms[variants.size()], "reference");
  for (std::size_t k = 0; k < variants.size(); ++k) row(variants[k].name, ms[k], same[k] ? "yes" : "NO");
  row("write and count only, no cast", ms[variants.size() + 1], "-");
  const Spread a = spread(ms[variants.size() + 2]);
  std::printf("\nThe adaptive estimator (at most %d per vertex, %.0f on average): %.1f ms per body (median; min %.1f, max %.1f)\n",
              directions, double(adaptive_rays) / double(mesh.vertex_count()), a.median, a.min, a.max);
  std::printf("\n%llu rays per body\n", static_cast<unsigned long long>(rays));
  if (!all_same) std::printf("A variant's view factors differ from compute_view_factors': a bug in that variant.\n");
  return all_same ? 0 : 1;
}
