// Ray casting for view factors (batched rtcOccluded1M streams) and direct visibility (rtcOccluded1).
#include "engine/visibility/view_factors.hpp"

#include <algorithm>
#include <array>
#include <iterator>
#include <utility>
#include <atomic>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "common/parallel.hpp"
#include "engine/sky/sky_model.hpp"
#include "engine/visibility/sampling.hpp"

namespace uvdose::visibility {
namespace {

using geometry::Vec3;
constexpr std::size_t kStream = 256;  // rays per rtcOccluded1M call
constexpr int kSweep = 16;            // cells per side of the disk grid that orders a batch
constexpr float kInf = std::numeric_limits<float>::infinity();
// How much a partly blocked vertex's error shrinks when its rays double: the fixed estimator's RMS
// on the body falls as N^-3/4 (docs/performance.md), so 2^-3/4.
const double kChangeDecayPerDoubling = std::pow(2.0, -0.75);

enum class Seen { sky, ground, blocked };

void set_ray(RTCRay& r, const Vec3& o, const Vec3& d, float tfar) {
  r.org_x = float(o.x);
  r.org_y = float(o.y);
  r.org_z = float(o.z);
  r.tnear = 0.0f;
  r.dir_x = float(d.x);
  r.dir_y = float(d.y);
  r.dir_z = float(d.z);
  r.time = 0.0f;
  r.tfar = tfar;
  r.mask = 0xffffffffu;
  r.id = 0;
  r.flags = 0;
}

// Where a vertex's rays start, in the mesh frame, and how high above the world's ground it is.
struct Origin {
  Vec3 at;                 // the offset origin (exact float values)
  double vertex_height_m;  // world z of the vertex itself: < 0 is under the ground
  double height_m;         // world z of the origin, clamped at 0 (an on-ground vertex's origin may dip a few ULPs)
};

Origin origin_of(const geometry::Mesh& mesh, std::span<const geometry::Vec3f> origins, std::size_t v) {
  const double ground_z = -mesh.frame_origin_m[2];
  const Vec3 at(origins[v]);
  return {at, double(mesh.positions_m[v][2]) - ground_z, std::max(0.0, at.z - ground_z)};
}

// Distance to the ground plane along d from an origin at height h, infinite for rays that do not descend.
float ground_distance(double height_m, const Vec3& d) { return d.z < 0 ? float(height_m / -d.z) : kInf; }

void check_origins(const geometry::Mesh& mesh, std::span<const geometry::Vec3f> origins) {
  if (origins.size() != mesh.vertex_count())
    throw std::invalid_argument("visibility: " + std::to_string(origins.size()) + " ray origins for " +
                                std::to_string(mesh.vertex_count()) + " vertices");
}

// Shoots `count` rays from o along dirs and classifies each; a vertex under the ground sees only ground.
struct StreamTracer {
  RTCScene scene;
  RTCIntersectContext context;
  std::vector<RTCRay> rays = std::vector<RTCRay>(kStream);
  explicit StreamTracer(RTCScene s, RTCIntersectContextFlags flags) : scene(s) {
    rtcInitIntersectContext(&context);
    context.flags = flags;
  }
  void trace(std::size_t count) { rtcOccluded1M(scene, &context, rays.data(), unsigned(count), sizeof(RTCRay)); }
  bool blocked(std::size_t j) const { return rays[j].tfar == -kInf; }
};

}  // namespace

namespace {

// A vertex's ray counts so far; integers and sums taken in a fixed order, so the same rays give the same bits.
struct Tally {
  std::uint32_t cast = 0, up = 0, sky = 0, ground = 0;
  double up_z = 0, sky_z = 0;  // sums of cos(theta) over the rising rays, and over the free ones
};

struct Estimate {
  float f_sky, f_gnd, moment;
};

// How a tally becomes factors (the horizon split is explained where `exact` is taken).
Estimate estimate_of(const Tally& t, const TangentFrame& frame, HorizonSplit split) {
  const std::uint32_t count = t.cast;
  if (split == HorizonSplit::exact) {
    // Post-stratification on the horizon: the cosine-weighted share of the directions that
    // rise is exactly (1 + n_z)/2 (the unobstructed tilted plane), so the rays only estimate
    // which fraction of each side is free. That takes the horizon's own sampling noise out
    // of every vertex (an unobstructed one becomes exact); a side that no ray sampled (its
    // share below about 1/N) is taken as free as the other.
    const double share_up = std::clamp((1.0 + frame.n.z) / 2.0, 0.0, 1.0);
    const std::uint32_t down = count - t.up;
    const double free_all = double(t.sky + t.ground) / count;
    const double free_up = t.up ? double(t.sky) / t.up : free_all, free_down = down ? double(t.ground) / down : free_all;
    Estimate e;
    e.f_sky = float(share_up * free_up);
    // The exact sum is at most 1; rounding to float must not push it over.
    e.f_gnd = float(std::min((1.0 - share_up) * free_down, 1.0 - double(e.f_sky)));
    // The zenith moment the same way: the free plane's, times the cos(theta)-weighted free share of
    // the rising rays (an unobstructed vertex is exact). cos(theta) <= 1 makes M <= F_sky exactly;
    // the two ratio estimates may cross by noise, so M is held under F_sky (a0 + a1 M stays >= 0).
    const double moment_free = sky::free_plane_zenith_moment(frame.n.z);
    const double free_up_z = t.up_z > 0 ? t.sky_z / t.up_z : free_up;
    e.moment = std::min(float(moment_free * free_up_z), e.f_sky);
    return e;
  }
  return {float(double(t.sky) / count), float(double(t.ground) / count), float(t.sky_z / count)};
}

// Traces the directions [first, last) of one vertex's sequence into `tally`, in batches of kStream.
class VertexSampler {
 public:
  VertexSampler(RTCScene scene, const std::vector<std::uint32_t>& sobol0, const std::vector<std::uint32_t>& sobol1)
      : tracer_(scene, RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT), sobol0_(sobol0), sobol1_(sobol1) {}

  void trace(const Origin& o, const TangentFrame& frame, std::uint32_t seed0, std::uint32_t seed1, std::uint32_t first,
             std::uint32_t last, Tally& tally) {
    for (std::uint32_t i0 = first; i0 < last; i0 += kStream) {
      const std::uint32_t m = std::min<std::uint32_t>(kStream, last - i0);
      // The batch is traced in the order of a serpentine sweep over the disk, not in sequence
      // order (which jumps across the hemisphere): neighbouring rays then visit the same BVH
      // nodes. Only counts are kept, so the order changes no count (and the sums' order is fixed).
      std::fill(std::begin(cell_count_), std::end(cell_count_), 0u);
      for (std::uint32_t j = 0; j < m; ++j) {
        const std::uint32_t i = i0 + j;
        float x, y, z;
        concentric_cosine_direction(to_unit_float(owen_scramble(sobol0_[i], seed0)),
                                    to_unit_float(owen_scramble(sobol1_[i], seed1)), x, y, z);
        local_[j] = {x, y, z};
        const int cx = std::clamp(int((x + 1.0f) * (kSweep / 2.0f)), 0, kSweep - 1);
        const int cy = std::clamp(int((y + 1.0f) * (kSweep / 2.0f)), 0, kSweep - 1);
        cell_[j] = std::uint16_t(cy * kSweep + (cy % 2 ? kSweep - 1 - cx : cx));
        ++cell_count_[cell_[j]];
      }
      std::uint32_t start = 0;
      for (auto& c : cell_count_) start += std::exchange(c, start);
      for (std::uint32_t j = 0; j < m; ++j) {
        const std::uint32_t k = cell_count_[cell_[j]]++;
        const Vec3 d = frame.to_world(local_[j][0], local_[j][1], local_[j][2]);
        set_ray(tracer_.rays[k], o.at, d, ground_distance(o.height_m, d));
        dir_z_[k] = float(d.z);
        tally.up += dir_z_[k] >= 0;
        if (dir_z_[k] >= 0) tally.up_z += dir_z_[k];
      }
      tracer_.trace(m);
      for (std::uint32_t j = 0; j < m; ++j) {
        if (tracer_.blocked(j)) continue;
        if (dir_z_[j] < 0) {
          ++tally.ground;
        } else {
          ++tally.sky;
          tally.sky_z += dir_z_[j];
        }
      }
      tally.cast += m;
    }
  }

 private:
  StreamTracer tracer_;
  const std::vector<std::uint32_t>& sobol0_;
  const std::vector<std::uint32_t>& sobol1_;
  std::array<float, kStream> dir_z_{};
  std::array<std::array<float, 3>, kStream> local_{};
  std::array<std::uint16_t, kStream> cell_{};
  std::uint32_t cell_count_[kSweep * kSweep] = {};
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
  const std::uint32_t salt = scramble_salt(sampling.scramble_seed);  // 0 for seed 0: today's scrambles
  // The two Sobol coordinates of each index, shared by all vertices (each scrambles them with its
  // own seeds): building them per ray was a third of the time of a view-factor pass.
  std::vector<std::uint32_t> sobol0(count), sobol1(count);
  for (std::uint32_t i = 0; i < count; ++i) sobol0[i] = reverse_bits(i), sobol1[i] = sobol_dimension1(i);
  std::atomic<std::uint64_t> total_cast{0};
  parallel_for(n, threads, 64, [&](std::size_t begin, std::size_t end) {
    VertexSampler sampler(scene, sobol0, sobol1);
    std::uint64_t local_cast = 0;
    for (std::size_t v = begin; v < end; ++v) {
      if (mask && !(*mask)[v]) continue;
      const Origin o = origin_of(mesh, origins, v);
      if (o.vertex_height_m < 0) {  // under the ground plane: nothing but ground
        vf.f_gnd[v] = 1.0f;
        continue;
      }
      const TangentFrame frame(Vec3(mesh.normals[v]));
      // XOR with the salt is a bijection of the vertex inputs: within a run every vertex keeps its own seeds.
      const std::uint32_t seed0 = hash32((std::uint32_t(v) * 2u + 0x9e3779b9u) ^ salt), seed1 = hash32(seed0 ^ 0x85ebca6bu);
      Tally tally;
      const auto pilot = std::uint32_t(kAdaptivePilotDirections);
      if (!adaptive || count <= pilot) {
        sampler.trace(o, frame, seed0, seed1, 0, count, tally);
      } else {
        // Rounds of doubling length from a quarter of the pilot; each round's change is the
        // difference between the F_sky estimate of all rays so far and that of the first half (the
        // target is on F_sky; the moment comes from the same rising rays; F_gnd takes what it gets).
        // One change alone is a poor error estimate (two estimates agree by chance more often than not when they are quantised to
        // 1/n), so the error is taken as the larger of this change and the last one scaled by the
        // decay expected over one doubling: a vertex stops only after two changes that agree.
        // The change is floored by a model of the error itself, share_up sqrt(p (1 - p)) n^-3/4 (a
        // scrambled net's error at a vertex whose rising rays are a fraction p free), so that a
        // partly blocked vertex whose estimates agree by chance still refines.
        auto change = [&](const Estimate& a, const Estimate& b) {
          const double share_up = std::clamp((1.0 + frame.n.z) / 2.0, 0.0, 1.0);
          const double p = tally.up ? double(tally.sky) / tally.up : 1.0;
          const double model = share_up * std::sqrt(p * (1 - p)) * std::pow(double(tally.cast), -0.75);
          return std::max(std::abs(double(a.f_sky) - b.f_sky), model);
        };
        sampler.trace(o, frame, seed0, seed1, 0, pilot / 4, tally);
        const Estimate quarter = estimate_of(tally, frame, split);
        sampler.trace(o, frame, seed0, seed1, pilot / 4, pilot / 2, tally);
        Estimate half = estimate_of(tally, frame, split);
        double last_change = change(half, quarter);
        for (std::uint32_t done = pilot / 2; done < count;) {
          const std::uint32_t next = std::min(count, 2 * done);
          sampler.trace(o, frame, seed0, seed1, done, next, tally);
          done = next;
          const Estimate now = estimate_of(tally, frame, split);
          const double this_change = change(now, half);
          if (done >= pilot && std::max(this_change, kChangeDecayPerDoubling * last_change) <= target) break;
          last_change = this_change;
          half = now;
        }
      }
      const Estimate e = estimate_of(tally, frame, split);
      vf.f_sky[v] = e.f_sky;
      vf.f_gnd[v] = e.f_gnd;
      vf.sky_zenith_moment[v] = e.moment;
      local_cast += tally.cast;
    }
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
    StreamTracer tracer(scene, RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT);
    std::vector<double> weight(kStream);
    std::vector<float> dir_z(kStream);
    for (std::size_t v = begin; v < end; ++v) {
      const Vec3 nrm(mesh.normals[v]);
      const Origin o = origin_of(mesh, origins, v);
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
        set_ray(tracer.rays[m], o.at, c.dir, ground_distance(o.height_m, c.dir));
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
      const Origin o = origin_of(mesh, origins, v);
      if (o.vertex_height_m < 0 || to_sun.z <= 0) continue;  // the ground plane hides the sun
      set_ray(ray, o.at, to_sun, kInf);
      rtcOccluded1(scene, &context, &ray);
      visible[v] = ray.tfar == -kInf ? 0.0f : 1.0f;
      ++local_cast;
    }
    cast += local_cast;
  });
  return cast;
}

}  // namespace uvdose::visibility
