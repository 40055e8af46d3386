// Exposure geometry benchmarks: view-factor error against run time (Owen-scrambled Sobol vs the paper's
// hemisphere grid, against a 65,536-direction reference) on the MakeHuman body at full resolution
// (13,380 vertices; --body parametric: the parametric mannequin at about 20k), and direct-sun
// visibility on one core against a plain rtcOccluded1 loop. Prints markdown tables.
// Also tried (issue 13): N directions only where a 32-direction screen finds the hemisphere partly
// blocked, the tilted-plane formula elsewhere.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "engine/geometry/makehuman_body.hpp"
#include "engine/geometry/mannequin.hpp"
#include "engine/visibility/embree_scene.hpp"
#include "engine/visibility/ray_origins.hpp"
#include "engine/visibility/view_factor_cache.hpp"
#include "engine/visibility/view_factors.hpp"

namespace {

using namespace uvdose;
using geometry::Vec3;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

struct Errors {
  double rms_sky, max_sky, rms_gnd, max_gnd;
};
Errors errors(const visibility::ViewFactors& a, const visibility::ViewFactors& ref) {
  Errors e{0, 0, 0, 0};
  const std::size_t n = ref.f_sky.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double ds = a.f_sky[i] - ref.f_sky[i], dg = a.f_gnd[i] - ref.f_gnd[i];
    e.rms_sky += ds * ds, e.rms_gnd += dg * dg;
    e.max_sky = std::max(e.max_sky, std::abs(ds)), e.max_gnd = std::max(e.max_gnd, std::abs(dg));
  }
  e.rms_sky = std::sqrt(e.rms_sky / n), e.rms_gnd = std::sqrt(e.rms_gnd / n);
  return e;
}

template <class F>
double best_time(int repeats, F&& f) {
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = Clock::now();
    f();
    best = std::min(best, seconds_since(t0));
  }
  return best;
}

// A kScreen-direction pass finds the vertices whose hemisphere is partly blocked; only they get N
// directions. An unblocked vertex sees sky and ground as an unobstructed tilted plane: exactly
// (1 + cos b)/2 and (1 - cos b)/2, no sampling noise. The risk is a small occluder the screen misses.
constexpr int kScreen = 32;
visibility::ViewFactors screened_view_factors(RTCScene scene, const geometry::Mesh& mesh, int n,
                                              const std::vector<geometry::Vec3f>& origins, int threads) {
  visibility::ViewFactors vf = visibility::compute_view_factors(scene, mesh, kScreen, origins, threads);
  std::vector<std::uint8_t> blocked(mesh.vertex_count(), 0);
  for (std::size_t i = 0; i < mesh.vertex_count(); ++i) {
    if (vf.f_sky[i] + vf.f_gnd[i] < 1.0f) {
      blocked[i] = 1;
    } else {
      vf.f_sky[i] = float((1 + mesh.normals[i][2]) / 2);
      vf.f_gnd[i] = 1.0f - vf.f_sky[i];
    }
  }
  const visibility::ViewFactors full = visibility::compute_view_factors(scene, mesh, n, origins, threads, &blocked);
  for (std::size_t i = 0; i < mesh.vertex_count(); ++i)
    if (blocked[i]) vf.f_sky[i] = full.f_sky[i], vf.f_gnd[i] = full.f_gnd[i];
  return vf;
}

}  // namespace

int main(int argc, char** argv) {
  // The reference is cached on disk: the first argument that is not a --flag names the directory.
  // --posture NAME measures another posture (sitting: skin surfaces that nearly touch);
  // --body parametric the parametric mannequin (about 20k vertices) of the earlier tables.
  // --adaptive-only: only the fixed and adaptive estimators (no plain fractions, screen or grid);
  // --error E (repeatable): also the adaptive estimator at target E with N = 4096 at most.
  std::string cache_dir = "build/bench/vf-cache", posture = "standing", body = "makehuman";
  bool adaptive_only = false;
  std::vector<double> errors_to_try;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--posture" && i + 1 < argc) posture = argv[++i];
    else if (a == "--body" && i + 1 < argc) body = argv[++i];
    else if (a == "--adaptive-only") adaptive_only = true;
    else if (a == "--error" && i + 1 < argc) errors_to_try.push_back(std::stod(argv[++i]));
    else if (a.rfind("--", 0) != 0) cache_dir = a;
  }
  const int threads = 2;
  geometry::Mesh mesh;
  if (body == "parametric") {
    geometry::MannequinOptions mo;
    mo.target_vertices = 20000;
    mo.posture = geometry::parse_posture(posture).value();
    mesh = geometry::make_mannequin(mo).value();
  } else {
    geometry::MakeHumanOptions mh;
    mh.posture = posture;
    mesh = geometry::build_makehuman_body(mh).value().mesh;
  }
  auto device = visibility::EmbreeDevice::create(threads).value();
  std::vector<const geometry::Mesh*> meshes{&mesh};
  auto scene = visibility::RayScene::build(device, meshes).value();
  const auto origins = visibility::ray_origins(mesh);
  std::printf("Body %s, %s: %zu vertices, %zu triangles; %d threads\n\n", body.c_str(), posture.c_str(), mesh.vertex_count(),
              mesh.triangles.size(), threads);

  // Reference: 65,536 directions per vertex, cached on disk (it takes minutes).
  const int kReference = 65536;
  const auto key = visibility::view_factor_key(mesh, {}, kReference);
  visibility::ViewFactors ref;
  if (auto cached = visibility::load_cached_view_factors(cache_dir, key, mesh.vertex_count())) {
    ref = std::move(*cached);
    std::printf("reference: %d directions (from cache)\n\n", kReference);
  } else {
    const auto t0 = Clock::now();
    ref = visibility::compute_view_factors(scene->get(), mesh, kReference, origins, threads);
    std::printf("reference: %d directions in %.1f s\n\n", kReference, seconds_since(t0));
    (void)visibility::store_cached_view_factors(cache_dir, key, ref);
  }

  std::printf("| N | method | rays/vertex | time (s, %d threads) | RMS F_sky | max F_sky | RMS F_gnd | max F_gnd |\n", threads);
  std::printf("|---:|---|---:|---:|---:|---:|---:|---:|\n");
  for (int n = 16; n <= (adaptive_only ? 2048 : 4096); n *= 2) {
    visibility::ViewFactors qmc, grid;
    const int repeats = n <= 512 ? 3 : 1;
    const double tq = best_time(repeats, [&] { qmc = visibility::compute_view_factors(scene->get(), mesh, n, origins, threads); });
    const Errors eq = errors(qmc, ref);
    std::printf("| %d | Sobol+Owen, cosine, exact horizon split | %d | %.3f | %.4f | %.4f | %.4f | %.4f |\n", n, n, tq, eq.rms_sky,
                eq.max_sky, eq.rms_gnd, eq.max_gnd);
    if (n >= 256) {
      visibility::ViewFactors adaptive;
      std::uint64_t cast = 0;
      visibility::SkySampling sampling;
      sampling.estimator = visibility::Estimator::adaptive;
      sampling.directions = n;
      const double ta = best_time(repeats, [&] {
        adaptive = visibility::compute_view_factors(scene->get(), mesh, sampling, origins, threads, nullptr,
                                                    visibility::HorizonSplit::exact, &cast);
      });
      const Errors ea = errors(adaptive, ref);
      std::printf("| %d | adaptive, target %.4f, at most %d | %.0f | %.3f | %.4f | %.4f | %.4f | %.4f |\n", n,
                  visibility::effective_target_error(sampling), n, double(cast) / mesh.vertex_count(), ta, ea.rms_sky,
                  ea.max_sky, ea.rms_gnd, ea.max_gnd);
    }
    // The ground side on a prefix of N/2, N/4, N/8 directions (SkySampling::ground_directions): F_sky
    // is the fixed estimator's to the bit, F_gnd that of the prefix.
    for (int share = 2; n >= 128 && share <= 8; share *= 2) {
      visibility::ViewFactors split;
      std::uint64_t cast = 0;
      visibility::SkySampling sampling;
      sampling.directions = n;
      sampling.ground_directions = n / share;
      const double tsp = best_time(repeats, [&] {
        split = visibility::compute_view_factors(scene->get(), mesh, sampling, origins, threads, nullptr,
                                                 visibility::HorizonSplit::exact, &cast);
      });
      const Errors es = errors(split, ref);
      std::printf("| %d | fixed, ground side %d | %.0f | %.3f | %.4f | %.4f | %.4f | %.4f |\n", n, n / share,
                  double(cast) / mesh.vertex_count(), tsp, es.rms_sky, es.max_sky, es.rms_gnd, es.max_gnd);
    }
    if (adaptive_only) {
      std::fflush(stdout);
      continue;
    }
    visibility::ViewFactors plain;
    const double tpl = best_time(repeats, [&] {
      plain = visibility::compute_view_factors(scene->get(), mesh, n, origins, threads, nullptr, visibility::HorizonSplit::sampled);
    });
    const Errors ep = errors(plain, ref);
    std::printf("| %d | Sobol+Owen, cosine, plain fractions | %d | %.3f | %.4f | %.4f | %.4f | %.4f |\n", n, n, tpl, ep.rms_sky,
                ep.max_sky, ep.rms_gnd, ep.max_gnd);
    if (n > kScreen) {
      visibility::ViewFactors screened;
      const double ts = best_time(repeats, [&] { screened = screened_view_factors(scene->get(), mesh, n, origins, threads); });
      const Errors es = errors(screened, ref);
      std::printf("| %d | screen %d, then Sobol+Owen where blocked | %d-%d | %.3f | %.4f | %.4f | %.4f | %.4f |\n", n, kScreen,
                  kScreen, kScreen + n, ts, es.rms_sky, es.max_sky, es.rms_gnd, es.max_gnd);
    }
    const double tg = best_time(repeats, [&] { grid = visibility::compute_view_factors_grid(scene->get(), mesh, n, origins, threads); });
    const Errors eg = errors(grid, ref);
    std::printf("| %d | paper grid (barycentres) | ~%d | %.3f | %.4f | %.4f | %.4f | %.4f |\n", n, n, tg, eg.rms_sky, eg.max_sky,
                eg.rms_gnd, eg.max_gnd);
    std::fflush(stdout);
  }

  for (const double target : errors_to_try) {
    visibility::ViewFactors adaptive;
    std::uint64_t cast = 0;
    const visibility::SkySampling sampling{visibility::Estimator::adaptive, 4096, target};
    const double ta = best_time(3, [&] {
      adaptive = visibility::compute_view_factors(scene->get(), mesh, sampling, origins, threads, nullptr,
                                                  visibility::HorizonSplit::exact, &cast);
    });
    const Errors ea = errors(adaptive, ref);
    std::printf("| 4096 | adaptive, --error %.4f | %.0f | %.3f | %.4f | %.4f | %.4f | %.4f |\n", target,
                double(cast) / mesh.vertex_count(), ta, ea.rms_sky, ea.max_sky, ea.rms_gnd, ea.max_gnd);
    std::fflush(stdout);
  }
  if (adaptive_only) return 0;

  // Direct visibility on one core for one sun direction (zenith 40 deg, azimuth 150 deg).
  const double z = 40 * std::numbers::pi / 180, a = 150 * std::numbers::pi / 180;
  const Vec3 s{std::sin(z) * std::sin(a), std::sin(z) * std::cos(a), std::cos(z)};
  std::vector<float> vis;
  std::size_t rays = 0;
  const double td = best_time(50, [&] { rays = visibility::direct_visibility(scene->get(), mesh, s, origins, 1, nullptr, true, vis); });
  // The same rays through a plain rtcOccluded1 loop.
  std::vector<RTCRay> plain;
  for (std::size_t i = 0; i < mesh.vertex_count(); ++i) {
    const Vec3 nrm(mesh.normals[i]);
    if (dot(nrm, s) <= 0) continue;
    const Vec3 o(origins[i]);
    RTCRay r{};
    r.org_x = float(o.x), r.org_y = float(o.y), r.org_z = float(o.z);
    r.dir_x = float(s.x), r.dir_y = float(s.y), r.dir_z = float(s.z);
    r.tfar = std::numeric_limits<float>::infinity();
    r.mask = 0xffffffffu;
    plain.push_back(r);
  }
  std::size_t blocked = 0;
  const double tp = best_time(50, [&] {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    blocked = 0;
    for (RTCRay r : plain) {
      rtcOccluded1(scene->get(), &ctx, &r);
      blocked += r.tfar < 0;
    }
  });
  std::printf("\n| direct visibility, 1 core | rays | time (ms) | rays/s |\n|---|---:|---:|---:|\n");
  std::printf("| direct_visibility (n.s culling, one rtcOccluded1 per ray) | %zu | %.3f | %.3g |\n", rays, td * 1e3, rays / td);
  std::printf("| plain rtcOccluded1 loop, same rays | %zu | %.3f | %.3g |\n", plain.size(), tp * 1e3, plain.size() / tp);
  std::printf("\n(%zu of the plain loop's rays blocked)\n", blocked);
  return 0;
}
