// Ray casting for view factors (rtcOccluded1M streams of whole sweeps) and direct visibility (rtcOccluded1).
#include "engine/visibility/view_factors.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/parallel.hpp"
#include "engine/visibility/hemisphere_rays.hpp"
#include "engine/visibility/sampling.hpp"

namespace uvdose::visibility {
namespace {

using geometry::Vec3;
constexpr std::size_t kStream = kHemisphereBatch;  // rays per rtcOccluded1M call, one vertex's batch
// Rays per rtcOccluded1M call of the rounds every vertex casts (the fixed estimator's N, the
// adaptive pilot): the batches of as many whole vertices as fit (see StreamTracer::trace).
constexpr std::size_t kFixedStream = 1024;
constexpr float kInf = std::numeric_limits<float>::infinity();
// How much a partly blocked vertex's error shrinks when its rays double: the fixed estimator's RMS
// on the body falls as N^-3/4 (docs/performance.md), so 2^-3/4.
const double kChangeDecayPerDoubling = std::pow(2.0, -0.75);

void check_origins(const geometry::Mesh& mesh, std::span<const geometry::Vec3f> origins) {
  if (origins.size() != mesh.vertex_count())
    throw std::invalid_argument("visibility: " + std::to_string(origins.size()) + " ray origins for " +
                                std::to_string(mesh.vertex_count()) + " vertices");
}

// Shoots `count` rays from o along dirs and classifies each; a vertex under the ground sees only ground.
struct StreamTracer {
  RTCScene scene;
  RTCIntersectContext context;
  std::vector<RTCRay> rays;
  StreamTracer(RTCScene s, RTCIntersectContextFlags flags, std::size_t capacity) : scene(s), rays(capacity) {
    rtcInitIntersectContext(&context);
    context.flags = flags;
  }
  // rtcOccluded1M streams of whole sweeps (incoherent flag): on the MakeHuman body (N = 128-512, 2
  // threads) the fastest cast of the hemisphere rays measured, every cast giving the same bits. One
  // rtcOccluded1 per ray costs 1.45x the pass (the direct rays, one direction each, are the other way
  // round), 4/8/16 packets 1.1-1.4x (1.4-1.5x formed across vertices), NM packets 1.03-1.2x, the
  // coherent flag 1.3x, streams of 32-64 rays 1.03-1.08x, flush-to-zero nothing. Streams of 1024
  // rays over several vertices beat one call per vertex by 4-5 % at N = 128 and 1-2 % at 256-512
  // (noise about 1 %), and the adaptive pilot's 32- and 64-ray rounds cast so are 6-9 % faster: the
  // rounds every vertex casts go in such streams, the adaptive rounds after the pilot one per vertex
  // batch (bench/bench_view_factor_casts.cpp, docs/performance.md "Hemisphere rays: streams,
  // packets or single rays").
  void trace(std::size_t count) {
    if (count) rtcOccluded1M(scene, &context, rays.data(), unsigned(count), sizeof(RTCRay));
  }
  bool blocked(std::size_t j) const { return rays[j].tfar == -kInf; }
};

// Traces vertices' directions into their tallies: one vertex's round, or the rounds of several together.
class VertexSampler {
 public:
  // `ground_end`: the descending directions of index >= ground_end are not cast (SkySampling::ground_directions).
  VertexSampler(RTCScene scene, const SobolTable& sobol, std::uint32_t ground_end)
      : tracer_(scene, RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT, kFixedStream), writer_(sobol), dir_z_(kFixedStream),
        ground_end_(ground_end) {}

  // The directions [first, last) of one vertex's sequence, one stream per batch of kStream.
  void trace(const HemisphereVertex& vertex, std::uint32_t first, std::uint32_t last, HemisphereTally& tally) {
    for (std::uint32_t i0 = first; i0 < last; i0 += kStream) {
      const std::uint32_t m = std::min<std::uint32_t>(kStream, last - i0);
      const std::uint32_t w = writer_.write(vertex, i0, m, tracer_.rays.data(), dir_z_.data(), tally, ground_end_);
      tracer_.trace(w);
      count_outcomes(tracer_.rays.data(), dir_z_.data(), w, tally);
    }
  }

  // The rounds [0, ends[0]), [ends[0], ends[1]), ... of each of `vertices`, their batches packed into
  // streams of up to kFixedStream rays; rounds[g * ends.size() + r] gets vertex g's tally after its
  // round r. Each vertex's rays are still written and counted batch after batch into one running
  // sum (the writer's fields and the count's are apart, so a tally after any round is what trace()
  // would leave), and a ray's outcome does not depend on its stream: the bits are trace()'s.
  void trace_rounds(std::span<const HemisphereVertex> vertices, std::span<const std::uint32_t> ends,
                    std::span<HemisphereTally> rounds) {
    std::size_t used = 0;
    segments_.clear();
    written_.assign(vertices.size(), HemisphereTally{});
    counted_.assign(vertices.size(), HemisphereTally{});
    auto flush = [&] {
      tracer_.trace(used);
      for (const Segment& s : segments_) {
        HemisphereTally& c = counted_[s.vertex];
        count_outcomes(&tracer_.rays[s.offset], &dir_z_[s.offset], s.rays, c);
        if (!s.round_end) continue;
        HemisphereTally& t = rounds[s.round];  // the writer's fields, kept when the round was written
        t.sky = c.sky, t.ground = c.ground, t.sky_z = c.sky_z;
      }
      used = 0;
      segments_.clear();
    };
    for (std::size_t g = 0; g < vertices.size(); ++g) {
      std::uint32_t first = 0;
      for (std::size_t r = 0; r < ends.size(); first = ends[r++]) {
        for (std::uint32_t i0 = first; i0 < ends[r]; i0 += kStream) {
          const std::uint32_t m = std::min<std::uint32_t>(kStream, ends[r] - i0);
          if (used + m > kFixedStream) flush();
          const std::uint32_t w =
              writer_.write(vertices[g], i0, m, &tracer_.rays[used], &dir_z_[used], written_[g], ground_end_);
          const bool round_end = i0 + m == ends[r];
          segments_.push_back({g, g * ends.size() + r, used, w, round_end});
          used += w;
        }
        rounds[g * ends.size() + r] = written_[g];
      }
    }
    // Segments, not rays: a vertex's last batches may write none (all descending past the ground's
    // prefix) and still end its round.
    if (!segments_.empty()) flush();
  }

 private:
  struct Segment {
    std::size_t vertex, round, offset;
    std::uint32_t rays;
    bool round_end;  // the round's last batch: its tally is complete once this is counted
  };
  StreamTracer tracer_;
  HemisphereRayWriter writer_;
  std::vector<float> dir_z_;
  std::vector<Segment> segments_;
  std::vector<HemisphereTally> written_, counted_;  // per vertex of trace_rounds: the writer's sums, the count's
  std::uint32_t ground_end_;
};

}  // namespace

ViewFactors compute_view_factors(RTCScene scene, const geometry::Mesh& mesh, const SkySampling& sampling,
                                 std::span<const geometry::Vec3f> origins, int threads,
                                 const std::vector<std::uint8_t>* mask, HorizonSplit split, std::uint64_t* rays_cast) {
  check_origins(mesh, origins);
  const std::size_t n = mesh.vertex_count();
  ViewFactors vf;
  vf.f_sky.assign(n, 0.0f);
  vf.f_gnd.assign(n, 0.0f);
  vf.sky_zenith_moment.assign(n, 0.0f);
  const auto count = std::uint32_t(std::max(sampling.directions, 1));
  const bool adaptive = sampling.estimator == Estimator::adaptive;
  const double target = effective_target_error(sampling);
  const SobolTable sobol(count);
  const std::uint32_t ground_end = ground_directions_of(sampling);
  const std::uint32_t salt = scramble_salt(sampling.scramble_seed);  // 0 for seed 0: the sampler's own scrambles
  std::atomic<std::uint64_t> total_cast{0};
  parallel_for(n, threads, 64, [&](std::size_t begin, std::size_t end) {
    VertexSampler sampler(scene, sobol, ground_end);
    std::uint64_t local_cast = 0;
    auto store = [&](std::size_t v, const HemisphereTally& tally, const TangentFrame& frame) {
      const HemisphereEstimate e = estimate_of(tally, frame, split);
      vf.f_sky[v] = e.f_sky;
      vf.f_gnd[v] = e.f_gnd;
      vf.sky_zenith_moment[v] = e.moment;
      local_cast += tally.cast;
    };
    const auto pilot = std::uint32_t(kAdaptivePilotDirections);
    const bool refines = adaptive && count > pilot;
    // The rounds every vertex casts (all `count` rays, or the adaptive pilot's three) are traced
    // for several vertices together, as many as fill one stream.
    const std::vector<std::uint32_t> ends = refines ? std::vector<std::uint32_t>{pilot / 4, pilot / 2, pilot}
                                                    : std::vector<std::uint32_t>{count};
    // About half of the directions past the ground's prefix descend and are not cast: a group of
    // vertices is sized by the rays they cast, not by their directions, to fill the stream.
    const std::uint32_t rays_expected = std::min(ends.back(), ground_end) + (ends.back() - std::min(ends.back(), ground_end)) / 2;
    const std::size_t group = std::max<std::size_t>(1, kFixedStream / rays_expected);
    // Rounds of doubling length from a quarter of the pilot; each round's change is the
    // difference between the F_sky estimate of all rays so far and that of the first half (the
    // target is on F_sky; the moment comes from the same rising rays; F_gnd takes what it gets).
    // One change alone is a poor error estimate (two estimates agree by chance more often than not when they are quantised to
    // 1/n), so the error is taken as the larger of this change and the last one scaled by the
    // decay expected over one doubling: a vertex stops only after two changes that agree.
    // The change is floored by a model of the error itself, share_up sqrt(p (1 - p)) n^-3/4 (a
    // scrambled net's error at a vertex whose rising rays are a fraction p free), so that a
    // partly blocked vertex whose estimates agree by chance still refines. The pilot's rounds come
    // traced already (`pilot_rounds`: the tallies after pilot/4, pilot/2 and pilot rays).
    auto refine = [&](std::size_t v, const HemisphereVertex& vertex, std::span<const HemisphereTally> pilot_rounds) {
      const TangentFrame& frame = vertex.frame;
      HemisphereTally tally;
      auto round = [&](std::uint32_t first, std::uint32_t last) {
        if (last <= pilot)
          tally = pilot_rounds[last == pilot / 4 ? 0 : last == pilot / 2 ? 1 : 2];
        else
          sampler.trace(vertex, first, last, tally);
      };
      auto change = [&](const HemisphereEstimate& a, const HemisphereEstimate& b) {
        const double share_up = std::clamp((1.0 + frame.n.z) / 2.0, 0.0, 1.0);
        const double p = tally.up ? double(tally.sky) / tally.up : 1.0;
        const double model = share_up * std::sqrt(p * (1 - p)) * std::pow(double(tally.cast), -0.75);
        return std::max(std::abs(double(a.f_sky) - b.f_sky), model);
      };
      round(0, pilot / 4);
      const HemisphereEstimate quarter = estimate_of(tally, frame, split);
      round(pilot / 4, pilot / 2);
      HemisphereEstimate half = estimate_of(tally, frame, split);
      double last_change = change(half, quarter);
      for (std::uint32_t done = pilot / 2; done < count;) {
        const std::uint32_t next = std::min(count, 2 * done);
        round(done, next);
        done = next;
        const HemisphereEstimate now = estimate_of(tally, frame, split);
        const double this_change = change(now, half);
        if (done >= pilot && std::max(this_change, kChangeDecayPerDoubling * last_change) <= target) break;
        last_change = this_change;
        half = now;
      }
      store(v, tally, frame);
    };
    std::vector<HemisphereVertex> pending;
    std::vector<std::size_t> pending_index;
    std::vector<HemisphereTally> rounds;
    auto trace_pending = [&] {
      rounds.assign(pending.size() * ends.size(), HemisphereTally{});
      sampler.trace_rounds(pending, ends, rounds);
      for (std::size_t g = 0; g < pending.size(); ++g) {
        if (refines)
          refine(pending_index[g], pending[g], std::span(rounds).subspan(g * ends.size(), ends.size()));
        else
          store(pending_index[g], rounds[g], pending[g].frame);
      }
      pending.clear();
      pending_index.clear();
    };
    for (std::size_t v = begin; v < end; ++v) {
      if (mask && !(*mask)[v]) continue;
      const HemisphereVertex vertex = hemisphere_vertex(mesh, origins, v, salt);
      if (vertex.start.vertex_height_m < 0) {  // under the ground plane: nothing but ground
        vf.f_gnd[v] = 1.0f;
        continue;
      }
      pending.push_back(vertex);
      pending_index.push_back(v);
      if (pending.size() == group) trace_pending();
    }
    if (!pending.empty()) trace_pending();
    total_cast += local_cast;
  });
  if (rays_cast) *rays_cast = total_cast;
  return vf;
}

ViewFactors compute_view_factors(RTCScene scene, const geometry::Mesh& mesh, int directions,
                                 std::span<const geometry::Vec3f> origins, int threads,
                                 const std::vector<std::uint8_t>* mask, HorizonSplit split) {
  SkySampling fixed;
  fixed.estimator = Estimator::fixed;
  fixed.directions = directions;
  return compute_view_factors(scene, mesh, fixed, origins, threads, mask, split);
}

ViewFactors compute_view_factors_grid(RTCScene scene, const geometry::Mesh& mesh, int cells_per_hemisphere,
                                      std::span<const geometry::Vec3f> origins, int threads) {
  check_origins(mesh, origins);
  // Rings of equal zenith width and 4 x rings sectors of equal azimuth width, on both hemispheres.
  const int rings = std::max(1, int(std::lround(std::sqrt(cells_per_hemisphere / 4.0))));
  const int sectors = std::max(4, cells_per_hemisphere / rings);
  struct Cell {
    Vec3 dir;
    double solid_angle;
  };
  std::vector<Cell> cells;
  const double dtheta = std::numbers::pi / 2 / rings, dphi = 2 * std::numbers::pi / sectors;
  for (int ring = 0; ring < 2 * rings; ++ring) {
    const double t0 = ring * dtheta, t1 = t0 + dtheta;
    const double omega = (std::cos(t0) - std::cos(t1)) * dphi;
    for (int s = 0; s < sectors; ++s) {
      const double p0 = s * dphi, p1 = p0 + dphi;
      // Barycentre of the cell on the sphere: integral of the direction over the cell, normalised.
      const double st = 0.5 * ((t1 - t0) - (std::sin(t1) * std::cos(t1) - std::sin(t0) * std::cos(t0)));
      const double ct = 0.5 * (std::sin(t1) * std::sin(t1) - std::sin(t0) * std::sin(t0));
      const Vec3 c{st * (std::sin(p1) - std::sin(p0)), st * (std::cos(p0) - std::cos(p1)), ct * dphi};
      cells.push_back({normalize(c), omega});
    }
  }
  const std::size_t n = mesh.vertex_count();
  ViewFactors vf;
  vf.f_sky.assign(n, 0.0f);
  vf.f_gnd.assign(n, 0.0f);
  vf.sky_zenith_moment.assign(n, 0.0f);
  parallel_for(n, threads, 64, [&](std::size_t begin, std::size_t end) {
    StreamTracer tracer(scene, RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT, kStream);
    std::vector<double> weight(kStream);
    std::vector<float> dir_z(kStream);
    for (std::size_t v = begin; v < end; ++v) {
      const Vec3 nrm(mesh.normals[v]);
      const RayStart o = ray_start(mesh, origins, v);
      if (o.vertex_height_m < 0) {
        vf.f_gnd[v] = 1.0f;
        continue;
      }
      double sky = 0, ground = 0, sky_z = 0;
      std::size_t m = 0;
      auto flush = [&] {
        tracer.trace(m);
        for (std::size_t j = 0; j < m; ++j) {
          if (tracer.blocked(j)) continue;
          (dir_z[j] < 0 ? ground : sky) += weight[j];
          if (dir_z[j] >= 0) sky_z += weight[j] * dir_z[j];
        }
        m = 0;
      };
      for (const Cell& c : cells) {
        const double cosine = dot(nrm, c.dir);
        if (cosine <= 0) continue;
        set_occlusion_ray(tracer.rays[m], o.at, c.dir, ground_distance(o.height_m, c.dir));
        weight[m] = cosine * c.solid_angle / std::numbers::pi;
        dir_z[m] = float(c.dir.z);
        if (++m == kStream) flush();
      }
      if (m) flush();
      vf.f_sky[v] = float(sky);
      vf.f_gnd[v] = float(ground);
      vf.sky_zenith_moment[v] = float(sky_z);
    }
  });
  return vf;
}

std::size_t direct_visibility(RTCScene scene, const geometry::Mesh& mesh, Vec3 to_sun,
                              std::span<const geometry::Vec3f> origins, int threads,
                              const std::vector<std::uint8_t>* mask, bool cull_facing_away, std::vector<float>& visible) {
  check_origins(mesh, origins);
  const std::size_t n = mesh.vertex_count();
  visible.assign(n, 0.0f);
  std::atomic<std::size_t> cast{0};
  parallel_for(n, threads, 2048, [&](std::size_t begin, std::size_t end) {
    // One rtcOccluded1 per ray: on these rays (one direction, about 10k per call) it is about 30 %
    // faster than coherent rtcOccluded1M streams or rtcOccluded8/16 packets on the same machine, with
    // identical results (bench/bench_exposure, docs/performance.md "Exposure minute and year").
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRay ray;
    std::size_t local_cast = 0;
    for (std::size_t v = begin; v < end; ++v) {
      if (mask && !(*mask)[v]) continue;
      const Vec3 nrm(mesh.normals[v]);
      if (cull_facing_away && dot(nrm, to_sun) <= 0) continue;
      const RayStart o = ray_start(mesh, origins, v);
      if (o.vertex_height_m < 0 || to_sun.z <= 0) continue;  // the ground plane hides the sun
      set_occlusion_ray(ray, o.at, to_sun, kInf);
      rtcOccluded1(scene, &context, &ray);
      visible[v] = ray.tfar == -kInf ? 0.0f : 1.0f;
      ++local_cast;
    }
    cast += local_cast;
  });
  return cast;
}

}  // namespace uvdose::visibility
