// `uvdose compare-vernez`: the built-in body's sky per anatomical site against Vernez et al. 2015's
// % of sky visible, per posture, as the Markdown tables of docs/body.md: the fraction of the sky
// hemisphere's solid angle a site sees (like with like) and its cosine-weighted F_sky, each site
// read by a dosimeter badge at its landmark (the default) and as the mean over its whole zones.
#include <cmath>
#include <iostream>
#include <numbers>

#include <fmt/format.h>

#include "cli/commands.hpp"
#include "cli/vernez_comparison.hpp"
#include "common/number_option.hpp"
#include "engine/exposure/mannequin_provider.hpp"
#include "engine/exposure/posed_body.hpp"
#include "engine/visibility/embree_scene.hpp"
#include "engine/visibility/ray_origins.hpp"
#include "engine/visibility/supports.hpp"
#include "engine/visibility/view_factors.hpp"

namespace uvdose::cli {
namespace {

struct CompareVernezOptions {
  std::string resolution = "full", cache_dir;
  int directions = 1024, threads = 0, sky_directions = 4096;
  double badge_radius_cm = 100.0 * vernez::kBadgeRadius_m;
  std::vector<std::string> choices;
};

// One posture's per-vertex measures (indexed like every posture of the body) and their zone sums.
struct PostureSky {
  std::vector<double> f_sky, sky_fraction;
  vernez::ZoneSums f_sky_zones, sky_fraction_zones;
};

// The fraction of the sky hemisphere's solid angle each vertex sees (its tangent plane and the body
// and seat block the rest): the mean of V(x, w) [n.w > 0] over `count` directions of a Fibonacci
// lattice, equal-area over the upper hemisphere, through the engine's direct-visibility rays.
// Skin pressed on a seat sees none.
Result<std::vector<double>> sky_fraction(const geometry::Mesh& body, const std::vector<visibility::SupportBox>& seat,
                                         int count, int threads) {
  auto device = visibility::EmbreeDevice::create(threads);
  if (!device) return device.error();
  const geometry::Mesh seat_mesh = visibility::boxes_mesh(seat, body);
  std::vector<const geometry::Mesh*> meshes{&body};
  if (!seat.empty()) meshes.push_back(&seat_mesh);
  auto scene = visibility::RayScene::build(*device, meshes);
  if (!scene) return scene.error();
  const auto origins = visibility::ray_origins(body);
  std::vector<std::uint8_t> lit = visibility::contact_vertices(body, seat, true);
  for (auto& v : lit) v = v ? 0 : 1;
  std::vector<double> sum(body.vertex_count(), 0.0);
  std::vector<float> visible;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < count; ++k) {
    const double z = (k + 0.5) / count, r = std::sqrt(1 - z * z), phi = golden * k;
    visibility::direct_visibility((*scene)->get(), body, {r * std::cos(phi), r * std::sin(phi), z}, origins, threads, &lit,
                                  true, visible);
    for (std::size_t i = 0; i < sum.size(); ++i) sum[i] += visible[i];
  }
  for (auto& v : sum) v /= count;
  return sum;
}

// The MakeHuman body the comparison reads: in a posture, or in the rest pose the dosimeters are placed on.
exposure::MannequinBodySettings body_settings(const CompareVernezOptions& o, bool rest_pose) {
  exposure::MannequinBodySettings body;
  body.body = geometry::BodyKind::makehuman;
  body.resolution = o.resolution;
  body.visibility.threads = o.threads;
  body.rest_pose = rest_pose;
  return body;
}

// The MakeHuman body in a posture on its support: per-vertex F_sky and sky fraction, and their zone sums.
Result<PostureSky> posture_sky(const CompareVernezOptions& o, const vernez::Column& column) {
  auto mesh = exposure::built_in_body_mesh(body_settings(o, false), column.posture);
  if (!mesh) return mesh.error();
  exposure::VisibilityOptions vo;
  vo.directions = o.directions;
  vo.threads = o.threads;
  vo.cache_dir = o.cache_dir;
  std::vector<exposure::Occluder> occluders;
  std::vector<visibility::SupportBox> seat;
  if (column.support == "chair" || column.support == "bench") {
    exposure::Occluder s;
    s.kind = column.support == "chair" ? exposure::Occluder::Kind::chair : exposure::Occluder::Kind::bench;
    occluders.push_back(s);
    auto boxes = visibility::support_boxes(s.kind, *mesh);
    if (!boxes) return boxes.error();
    seat = std::move(*boxes);
  }
  auto fraction = sky_fraction(*mesh, seat, o.sky_directions, o.threads);
  if (!fraction) return fraction.error();
  auto pb = exposure::PosedBody::build(std::move(*mesh), occluders, vo);
  if (!pb) return pb.error();
  const auto& m = (*pb)->mesh();
  PostureSky sky;
  sky.f_sky.assign((*pb)->f_sky().begin(), (*pb)->f_sky().end());
  sky.sky_fraction = std::move(*fraction);
  for (std::size_t i = 0; i < m.vertex_count(); ++i) {
    const auto& name = m.zone_names[m.vertex_zone[i]];
    const double a = m.vertex_area_m2[i];
    auto& f = sky.f_sky_zones[name];
    f.area_m2 += a, f.value_area_m2 += a * sky.f_sky[i];
    auto& g = sky.sky_fraction_zones[name];
    g.area_m2 += a, g.value_area_m2 += a * sky.sky_fraction[i];
  }
  return sky;
}

// Where each dosimeter sits on the rest body, and how much skin its badge holds.
std::string placement_table(const geometry::Mesh& rest, const std::vector<vernez::Dosimeter>& dosimeters) {
  std::string out =
      "| site | dosimeter | rule | zone | landmark x, y, z (m) | badge vertices | badge area (cm2) |\n"
      "|---|---|---|---|---|---|---|\n";
  const auto sites = vernez::sites();
  const auto rules = vernez::placements();
  for (const auto& d : dosimeters) {
    const auto& r = rules[d.site];
    const auto& p = rest.positions_m[d.landmark];
    out += fmt::format("| {} | {} | {}{} | `{}` | {:.3f}, {:.3f}, {:.3f} | {} | {:.1f} |\n", sites[d.site].name, r.where,
                       vernez::landmark_name(r.landmark), r.midline ? ", midline" : "", d.zone, p[0], p[1], p[2],
                       d.badge.vertices.size(), 1e4 * d.badge.area_m2);
  }
  return out;
}

// One Markdown table of the sites against the published values, for one measure; its second column
// says how each site was read (its dosimeter, or its zones).
std::string table(const std::vector<vernez::Column>& columns, const std::vector<vernez::ColumnResult>& results,
                  bool by_dosimeter) {
  std::string out = by_dosimeter ? "| site | dosimeter |" : "| site | uvdose zones |", rule = "|---|---|";
  for (const auto& c : columns) {
    out += fmt::format(" {} (`{}`{}) uvdose | published | diff |", c.name, c.posture, c.support == "none" ? "" : ", " + c.support);
    rule += "---|---|---|";
  }
  out += "\n" + rule + "\n";
  const auto sites = vernez::sites();
  for (std::size_t s = 0; s < sites.size(); ++s) {
    std::string how;
    if (by_dosimeter) how = std::string(vernez::placements()[s].where);
    for (auto z : sites[s].zones)
      if (!by_dosimeter) how += fmt::format("{}`{}`", how.empty() ? "" : ", ", z);
    out += fmt::format("| {}{} | {} |", sites[s].name, vernez::is_duplicated_row(s) ? " (*)" : "", how);
    for (const auto& r : results)
      out += fmt::format(" {:.1f} | {:.1f} | {:+.1f} |", r.uvdose_pct[s], r.published_pct[s], r.uvdose_pct[s] - r.published_pct[s]);
    out += "\n";
  }
  out += "| mean absolute difference | |";
  for (const auto& r : results) out += fmt::format(" | | {:.1f} |", r.mad_all);
  out += "\n| same, without (*) | |";
  for (const auto& r : results) out += fmt::format(" | | {:.1f} |", r.mad_without_dup);
  return out + "\n";
}

// The mean absolute differences per column, for each way of reading the sites and each measure.
std::string mad_table(const std::vector<vernez::Column>& columns,
                      const std::vector<std::pair<std::string, const std::vector<vernez::ColumnResult>*>>& rows) {
  std::string out = "| sites read by, measure |", rule = "|---|";
  for (const auto& c : columns) out += fmt::format(" {} (`{}`) |", c.name, c.posture), rule += "---|";
  out += "\n" + rule + "\n";
  for (const auto& [label, results] : rows) {
    out += fmt::format("| {} |", label);
    for (const auto& r : *results) out += fmt::format(" {:.1f} / {:.1f} |", r.mad_all, r.mad_without_dup);
    out += "\n";
  }
  return out;
}

int run_compare_vernez(const CompareVernezOptions& o) {
  auto fail = [](const std::string& m) { return std::cerr << "uvdose compare-vernez: " << m << "\n", 1; };
  auto columns = vernez::default_columns();
  for (const auto& text : o.choices) {
    auto choice = vernez::parse_choice(text);
    if (!choice) return fail("--choice " + choice.message());
    columns[choice->first] = choice->second;
  }
  // The dosimeters are placed once, on the rest pose: every posture shares its vertices, so each
  // badge reads the same skin in every column.
  auto rest = exposure::built_in_body_mesh(body_settings(o, true), "standing");
  if (!rest) return fail("rest pose: " + rest.message());
  auto dosimeters = vernez::place_dosimeters(*rest, o.badge_radius_cm / 100.0);
  if (!dosimeters) return fail(dosimeters.message());
  std::vector<vernez::ColumnResult> zone_fraction, zone_f_sky, badge_fraction, badge_f_sky;
  for (std::size_t c = 0; c < columns.size(); ++c) {
    auto sky = posture_sky(o, columns[c]);
    if (!sky) return fail(fmt::format("{} ({}): {}", columns[c].name, columns[c].posture, sky.message()));
    if (sky->f_sky.size() != rest->vertex_count())
      return fail(fmt::format("{}: {} vertices, the rest pose {}", columns[c].posture, sky->f_sky.size(), rest->vertex_count()));
    auto fraction_sites = vernez::site_readings(*dosimeters, sky->sky_fraction);
    auto f_sky_sites = vernez::site_readings(*dosimeters, sky->f_sky);
    if (!fraction_sites) return fail(fraction_sites.message());
    if (!f_sky_sites) return fail(f_sky_sites.message());
    std::string error;
    auto keep = [&error](std::vector<vernez::ColumnResult>& out, Result<vernez::ColumnResult> r) {
      if (r) out.push_back(std::move(*r));
      else if (error.empty()) error = r.message();
    };
    keep(zone_fraction, vernez::compare_column(c, sky->sky_fraction_zones));
    keep(zone_f_sky, vernez::compare_column(c, sky->f_sky_zones));
    keep(badge_fraction, vernez::compare_values(c, *fraction_sites));
    keep(badge_f_sky, vernez::compare_values(c, *f_sky_sites));
    if (!error.empty()) return fail(error);
  }
  const auto fraction_head = fmt::format("sky fraction (solid angle of the sky hemisphere seen, {} directions)", o.sky_directions);
  const auto f_sky_head = fmt::format("F_sky (cosine-weighted, {} directions per vertex)", o.directions);
  std::cout << fmt::format("Dosimeters: a badge of radius {:.1f} cm (the skin within it on the landmark's side) at "
                           "each site's landmark, placed on the rest pose:\n\n", o.badge_radius_cm)
            << placement_table(*rest, *dosimeters)
            << "\nSites read by dosimeter (the mean of a paired site's two), " << fraction_head << ", against Vis:\n\n"
            << table(columns, badge_fraction, true)
            << "\nSites read by dosimeter, " << f_sky_head << ", against Vis:\n\n"
            << table(columns, badge_f_sky, true)
            << "\nSites read as the area-weighted mean over their zones, " << fraction_head << ", against Vis:\n\n"
            << table(columns, zone_fraction, false)
            << "\nSites read as zone means, " << f_sky_head << ", against Vis:\n\n"
            << table(columns, zone_f_sky, false)
            << "\nMean absolute difference per posture, in points (13 sites / without (*)):\n\n"
            << mad_table(columns, {{"dosimeters, sky fraction", &badge_fraction},
                                   {"zone means, sky fraction", &zone_fraction},
                                   {"dosimeters, F_sky", &badge_f_sky},
                                   {"zone means, F_sky", &zone_f_sky}})
            << fmt::format("\n(*) repeats Upper back value for value in the source. uvdose: 100 x the measure, MakeHuman "
                           "body at resolution {}.\n", o.resolution);
  return std::cout.good() ? 0 : 1;
}

}  // namespace

void register_compare_vernez(CLI::App& app, Runner& run) {
  auto opt = std::make_shared<CompareVernezOptions>();
  auto* sub = app.add_subcommand("compare-vernez",
                                 "the built-in body's sky view factor per anatomical site (a dosimeter badge at each site's "
                                 "landmark, and the mean over its zones) against Vernez et al. 2015, Table S1 (% of sky "
                                 "visible), per posture (Markdown)");
  sub->add_option("--resolution", opt->resolution, "MakeHuman body resolution")->capture_default_str();
  sub->add_option("--directions", opt->directions, "cosine-weighted directions per vertex")
      ->check(finite_in(1, 1 << 20))
      ->capture_default_str();
  sub->add_option("--sky-directions", opt->sky_directions, "equal-area sky directions for the sky fraction")
      ->check(finite_in(16, 1 << 20))
      ->capture_default_str();
  sub->add_option("--threads", opt->threads, "threads (0: all)")->check(finite_in(0, 4096))->capture_default_str();
  sub->add_option("--badge-radius-cm", opt->badge_radius_cm,
                  "radius of each site's dosimeter badge around its landmark, on the rest pose")
      ->check(finite_in(0.1, 50))
      ->capture_default_str();
  sub->add_option("--cache-dir", opt->cache_dir, "on-disk view-factor cache");
  sub->add_option("--choice", opt->choices,
                  "COLUMN=POSTURE[:SUPPORT]: compare this posture for a column (repeatable; e.g. Seated=sitting:chair)");
  sub->callback([&run, opt] { run = [opt] { return run_compare_vernez(*opt); }; });
}

}  // namespace uvdose::cli
