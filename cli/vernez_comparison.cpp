// Vernez et al. 2015 (J Expo Sci Environ Epidemiol 25:113-118, doi 10.1038/jes.2014.6), Table S1,
// as MeteoSwiss's python-TAMER publishes it (tch521/python-TAMER, python_tamer/SpecificDoses.py,
// SpecificDoses.ER_from_posture, default Vis_table; read at commit 7014c7d5), the site-to-zone,
// site-to-dosimeter and column-to-posture choices docs/body.md explains.
#include "cli/vernez_comparison.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <fmt/format.h>

#include "engine/geometry/vec3.hpp"

namespace uvdose::cli::vernez {
namespace {

const std::vector<Site> kSites = {
    {"Face", {"forehead", "eyes", "nose", "cheek_left", "cheek_right", "lips", "chin"},
     "the face below the hairline; python-TAMER reads a forehead dosimeter as Face"},
    {"Skull", {"skull_top", "head_back"}, "the cranium above and behind the face (the ears are neither)"},
    {"Forearm", {"forearm_outer_left", "forearm_outer_right"},
     "the outer forearm, where the dosimeters are (python-TAMER files 'extern radial' and 'wrist: radius head' here)"},
    {"Upper arm", {"upper_arm_outer_left", "upper_arm_outer_right"},
     "the outer upper arm, where a dosimeter is worn (python-TAMER: elbow, biceps); the inner face lies against the trunk"},
    {"Neck", {"neck_back"},
     "the nape: 84 % kneeling and 82 % bowing are out of reach of the front of a bowed neck, which faces the chest"},
    {"Top of shoulders", {"shoulder_top_left", "shoulder_top_right"}, "the upward skin over the trapezius"},
    {"Belly", {"belly"}, "the belly zone (python-TAMER also files a chest dosimeter here)"},
    {"Upper back", {"upper_back"}, "the thoracic back (python-TAMER: trapezius)"},
    {"Hand", {"hand_back_left", "hand_back_right"}, "the back of the hand, where a dosimeter is worn; the palm faces the thigh"},
    {"Shoulder", {"shoulder_left", "shoulder_right"}, "the deltoid (python-TAMER: deltoid, shoulder)"},
    {"Upper leg", {"thigh_front_left", "thigh_front_right", "knee_left", "knee_right"},
     "front of the thigh and the knee (python-TAMER: thigh, knee); seated 65 % rules out the thigh's back, on the seat"},
    {"Lower leg", {"lower_leg_back_left", "lower_leg_back_right"},
     "the calf: kneeling 63 % is out of reach of the shin, which lies on the ground, and seated 33 % (standing 50 %) "
     "is the calf under the seat; the shin sees as much sky seated as standing"},
    {"Lower back", {"lower_back"}, "the lumbar back (python-TAMER: low back)"},
};

// Where each site's dosimeter is worn, decided from anatomy and python-TAMER's dosimeter names
// before the comparison was first run with them, and not changed after (docs/body.md, "Sites as
// dosimeter positions"): the zone is one of the site's zones of kSites, the rule says which point
// of it a badge is pinned on.
const std::vector<Placement> kPlacements = {
    {"Face", {"forehead"}, Landmark::centre, true, "middle of the forehead",
     "python-TAMER reads a forehead dosimeter as Face, and the forehead is where the studies wear the face's "
     "badge (on a headband or cap): its middle, on the midline between brows and hairline"},
    {"Skull", {"skull_top"}, Landmark::highest, true, "vertex of the head",
     "the top of the head (its highest point), where a dosimeter on the crown or a cap's top sits"},
    {"Forearm", {"forearm_outer_left", "forearm_outer_right"}, Landmark::centre, false, "middle of the outer forearm",
     "python-TAMER's 'extern radial': the dorsal-radial face of the forearm at mid-length; the wrist end borders the "
     "hand, a site of its own"},
    {"Upper arm", {"upper_arm_outer_left", "upper_arm_outer_right"}, Landmark::centre, false,
     "middle of the outer upper arm", "the lateral arm between deltoid and elbow, where an arm badge is strapped"},
    {"Neck", {"neck_back"}, Landmark::lowest, true, "base of the nape",
     "the nape's lowest midline point (C7, above the collar), where a neck badge is pinned: the upper nape is "
     "under the hairline and the occiput"},
    {"Top of shoulders", {"shoulder_top_left", "shoulder_top_right"}, Landmark::centre, false,
     "middle of the shoulder's top", "the upward skin between neck and acromion (the trapezius's top) at its middle"},
    {"Belly", {"belly"}, Landmark::centre, true, "middle of the belly",
     "a badge on the front of the trunk (python-TAMER files chest and belly here): the belly's middle, on the midline"},
    {"Upper back", {"upper_back"}, Landmark::centre, true, "between the shoulder blades",
     "the middle of the thoracic back, on the spine"},
    {"Hand", {"hand_back_left", "hand_back_right"}, Landmark::centre, false, "middle of the back of the hand",
     "the back of the hand at its middle (the palm faces the thigh or the work)"},
    {"Shoulder", {"shoulder_left", "shoulder_right"}, Landmark::highest, false, "top of the deltoid",
     "python-TAMER's deltoid and shoulder: a badge pinned on the point of the shoulder, the deltoid's highest skin "
     "under the acromion; the rest of the cap is the arm's vertical side"},
    {"Upper leg", {"thigh_front_left", "thigh_front_right"}, Landmark::centre, false, "front of the thigh, mid-length",
     "python-TAMER's thigh: the front of the thigh halfway between groin and knee (its top when seated); the knee "
     "is a joint a badge does not stay on"},
    {"Lower leg", {"lower_leg_back_left", "lower_leg_back_right"}, Landmark::centre, false, "middle of the calf",
     "the calf (the site's zone, kSites says why) at its middle"},
    {"Lower back", {"lower_back"}, Landmark::centre, true, "lumbar midline",
     "python-TAMER's low back: the lumbar back's middle, on the spine"},
};

// Rows as sites(), columns Seated, Kneeling, Standing erect arms down, Standing erect arms up,
// Standing bowing: % of the sky visible (Vis), exactly as the source lists them.
constexpr std::array<std::array<double, 5>, 13> kPublishedPct = {{
    {53.7, 28.7, 46.6, 44.9, 19.2},
    {56.2, 66.6, 61.1, 58.4, 67.5},
    {62.3, 56.5, 49.4, 53.1, 62.1},
    {51.7, 60.5, 45.9, 65.3, 61.6},
    {58.3, 84.3, 67.6, 65.2, 81.6},
    {35.9, 50.3, 48.6, 45.7, 85.3},
    {58.1, 45.1, 50.3, 49.6, 15.2},
    {35.9, 50.3, 48.6, 45.7, 85.3},
    {59.2, 58.8, 42.4, 55.0, 58.5},
    {68.0, 62.0, 63.0, 67.1, 64.0},
    {65.4, 45.4, 50.9, 51.0, 43.5},
    {32.8, 63.4, 49.7, 50.3, 50.0},
    {44.9, 51.6, 56.6, 53.4, 86.9},
}};

constexpr std::size_t kTopOfShoulders = 5;

}  // namespace

std::span<const Site> sites() { return kSites; }

std::vector<Column> default_columns() {
  return {
      {"Seated", "sitting", "bench",
       "the source names the column only; its lower back (45 %, standing 57 %) and upper back (36 %) are far above skin "
       "against a backrest (uvdose's chair: 10 %), and its face (54 %, standing 47 %) is not bowed: upright on a seat "
       "without a backrest"},
      {"Kneeling", "kneeling_gardening", "none",
       "the face at 29 % (standing 47 %) and the nape at 84 % need a bowed head: the kneeling that looks down at the work"},
      {"Standing erect arms down", "standing", "none", "the same posture"},
      {"Standing erect arms up", "standing_arms_raised", "none", "the same posture"},
      {"Standing bowing", "bending_forward", "none", "the trunk bowed forward over straight legs"},
  };
}

double published_pct(std::size_t site, std::size_t column) { return kPublishedPct.at(site).at(column); }

bool is_duplicated_row(std::size_t site) { return site == kTopOfShoulders; }

Result<double> site_mean(const Site& site, const ZoneSums& zones) {
  double area = 0, sum = 0;
  for (const auto zone : site.zones) {
    const auto it = zones.find(zone);
    if (it == zones.end() || !(it->second.area_m2 > 0))
      return make_error(fmt::format("site '{}': the body has no zone '{}'", site.name, zone));
    area += it->second.area_m2, sum += it->second.value_area_m2;
  }
  return sum / area;
}

Result<ColumnResult> compare_column(std::size_t column, const ZoneSums& zones) {
  std::vector<double> measure;
  for (const auto& site : kSites) {
    auto f = site_mean(site, zones);
    if (!f) return f.error();
    measure.push_back(*f);
  }
  return compare_values(column, measure);
}

Result<ColumnResult> compare_values(std::size_t column, const std::vector<double>& site_measure) {
  if (column >= kPublishedPct[0].size()) return make_error(fmt::format("column {}: the table has 5", column));
  if (site_measure.size() != kSites.size())
    return make_error(fmt::format("{} site values: the table has {} sites", site_measure.size(), kSites.size()));
  ColumnResult r;
  double all = 0, without = 0;
  for (std::size_t s = 0; s < kSites.size(); ++s) {
    r.uvdose_pct.push_back(100.0 * site_measure[s]);
    r.published_pct.push_back(published_pct(s, column));
    const double d = std::abs(r.uvdose_pct.back() - r.published_pct.back());
    all += d;
    if (!is_duplicated_row(s)) without += d;
  }
  r.mad_all = all / double(kSites.size());
  r.mad_without_dup = without / double(kSites.size() - 1);
  return r;
}

std::span<const Placement> placements() { return kPlacements; }

std::string_view landmark_name(Landmark rule) {
  switch (rule) {
    case Landmark::centre: return "centre";
    case Landmark::highest: return "highest";
    case Landmark::lowest: return "lowest";
  }
  return "?";  // not reached: every Landmark has its case
}

Result<std::uint32_t> landmark_vertex(const geometry::Mesh& rest, std::string_view zone, Landmark rule, bool midline) {
  const auto named = std::find(rest.zone_names.begin(), rest.zone_names.end(), zone);
  if (named == rest.zone_names.end()) return make_error(fmt::format("the body has no zone '{}'", zone));
  const auto id = static_cast<std::uint16_t>(named - rest.zone_names.begin());
  // The centroid is the whole zone's (a midline rule still means the middle of the zone); the
  // candidates are the zone's vertices, on the midline if the rule says so.
  geometry::Vec3 centroid{0, 0, 0};
  double area_m2 = 0;
  std::vector<std::uint32_t> candidates;
  for (std::size_t v = 0; v < rest.vertex_count(); ++v) {
    if (rest.vertex_zone[v] != id) continue;
    const geometry::Vec3 p(rest.positions_m[v]);
    centroid += p * rest.vertex_area_m2[v], area_m2 += rest.vertex_area_m2[v];
    if (!midline || std::abs(p.x) <= kMidlineTolerance_m) candidates.push_back(static_cast<std::uint32_t>(v));
  }
  if (candidates.empty())
    return make_error(fmt::format("zone '{}' has no vertex{}", zone, midline ? " on the midline" : ""));
  if (area_m2 > 0) centroid = centroid / area_m2;
  // Each rule as a score to minimise; ties go to the lowest vertex index (the scan's order).
  auto score = [&](std::uint32_t v) {
    const geometry::Vec3 p(rest.positions_m[v]);
    switch (rule) {
      case Landmark::centre: return length(p - centroid);
      case Landmark::highest: return -p.z;
      case Landmark::lowest: return p.z;
    }
    return 0.0;  // not reached
  };
  std::uint32_t best = candidates.front();
  double best_score = score(best);
  for (const auto v : candidates)
    if (const double s = score(v); s < best_score) best = v, best_score = s;
  return best;
}

Badge badge_of(const geometry::Mesh& rest, std::uint32_t landmark, double radius_m) {
  const geometry::Vec3 centre(rest.positions_m.at(landmark)), facing(rest.normals.at(landmark));
  std::map<std::uint32_t, double> weight_m2;
  constexpr int n = kBadgeSubdivision;
  for (const auto& t : rest.triangles) {
    const geometry::Vec3 a(rest.positions_m[t[0]]), b(rest.positions_m[t[1]]), c(rest.positions_m[t[2]]);
    // A triangle none of whose points can be within the radius is skipped: every point of it is
    // within its longest edge of each corner.
    const double edge_m = std::max({length(b - a), length(c - b), length(a - c)});
    if (std::min({length(a - centre), length(b - centre), length(c - centre)}) > radius_m + edge_m) continue;
    const geometry::Vec3 n_mean = geometry::Vec3(rest.normals[t[0]]) + geometry::Vec3(rest.normals[t[1]]) +
                                  geometry::Vec3(rest.normals[t[2]]);
    if (!(dot(n_mean, facing) > 0)) continue;
    const double sub_area_m2 = 0.5 * length(cross(b - a, c - a)) / (n * n);
    // The sub-triangles' centres in barycentric coordinates (u along a->b, v along a->c): the
    // n(n+1)/2 upright ones at ((i + 1/3)/n, (j + 1/3)/n), the n(n-1)/2 inverted at ((i + 2/3)/n, (j + 2/3)/n).
    for (int i = 0; i < n; ++i)
      for (int j = 0; i + j < n; ++j)
        for (const double shift : {1.0 / 3.0, 2.0 / 3.0}) {
          if (shift > 0.5 && i + j == n - 1) continue;
          const double u = (i + shift) / n, v = (j + shift) / n, w = 1 - u - v;
          if (length(a * w + b * u + c * v - centre) > radius_m) continue;
          weight_m2[t[0]] += w * sub_area_m2, weight_m2[t[1]] += u * sub_area_m2, weight_m2[t[2]] += v * sub_area_m2;
        }
  }
  Badge out;
  for (const auto& [v, w] : weight_m2) out.vertices.push_back(v), out.weight_m2.push_back(w), out.area_m2 += w;
  return out;
}

Result<std::vector<Dosimeter>> place_dosimeters(const geometry::Mesh& rest, double radius_m) {
  if (!(radius_m > 0)) return make_error(fmt::format("badge radius {} m: must be positive", radius_m));
  std::vector<Dosimeter> out;
  for (std::size_t s = 0; s < kPlacements.size(); ++s) {
    const auto& p = kPlacements[s];
    for (const auto zone : p.zones) {
      auto landmark = landmark_vertex(rest, zone, p.landmark, p.midline);
      if (!landmark) return make_error(fmt::format("site '{}': {}", p.site, landmark.message()));
      Dosimeter d;
      d.site = s, d.zone = std::string(zone), d.landmark = *landmark;
      d.badge = badge_of(rest, *landmark, radius_m);
      if (!(d.badge.area_m2 > 0))
        return make_error(fmt::format("site '{}': no skin within {} m of its landmark in '{}'", p.site, radius_m, zone));
      out.push_back(std::move(d));
    }
  }
  return out;
}

double dosimeter_reading(const Dosimeter& d, std::span<const double> per_vertex) {
  double sum = 0;
  for (std::size_t i = 0; i < d.badge.vertices.size(); ++i) sum += d.badge.weight_m2[i] * per_vertex[d.badge.vertices[i]];
  return d.badge.area_m2 > 0 ? sum / d.badge.area_m2 : 0.0;
}

Result<std::vector<double>> site_readings(const std::vector<Dosimeter>& dosimeters, std::span<const double> per_vertex) {
  std::vector<double> sum(kSites.size(), 0.0);
  std::vector<int> count(kSites.size(), 0);
  for (const auto& d : dosimeters) {
    if (d.site >= kSites.size()) return make_error(fmt::format("a dosimeter of site {}: the table has {}", d.site, kSites.size()));
    sum[d.site] += dosimeter_reading(d, per_vertex), ++count[d.site];
  }
  for (std::size_t s = 0; s < sum.size(); ++s) {
    if (count[s] == 0) return make_error(fmt::format("site '{}' has no dosimeter", kSites[s].name));
    sum[s] /= count[s];
  }
  return sum;
}

Result<std::pair<std::size_t, Column>> parse_choice(std::string_view text) {
  // fmt rather than string concatenation: GCC 12 warns falsely (-Wrestrict) on chains of +.
  const auto eq = text.find('=');
  if (eq == std::string_view::npos) return make_error(fmt::format("'{}': expected COLUMN=POSTURE[:SUPPORT] (e.g. Seated=sitting:chair)", text));
  const std::string_view name = text.substr(0, eq), rest = text.substr(eq + 1);
  const auto columns = default_columns();
  for (std::size_t c = 0; c < columns.size(); ++c) {
    if (columns[c].name != name) continue;
    Column out = columns[c];
    const auto colon = rest.find(':');
    out.posture = std::string(rest.substr(0, colon));
    out.support = colon == std::string_view::npos ? "none" : std::string(rest.substr(colon + 1));
    out.why = "chosen on the command line";
    if (out.posture.empty()) return make_error(fmt::format("'{}': no posture after '='", text));
    if (out.support != "none" && out.support != "chair" && out.support != "bench")
      return make_error(fmt::format("'{}': support '{}': expected none, chair or bench", text, out.support));
    return std::pair{c, out};
  }
  std::string known;
  for (const auto& c : columns) known += fmt::format("{}{}", known.empty() ? "" : ", ", c.name);
  return make_error(fmt::format("'{}': no column '{}' (columns: {})", text, name, known));
}

}  // namespace uvdose::cli::vernez
