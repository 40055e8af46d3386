// The comparison of the built-in body's sky view factors with Vernez et al. 2015's Table S1 (% of
// the sky visible per anatomical site and posture): the published table, which uvdose zones each
// site is, where on the rest-pose body each site's dosimeter sits, which uvdose posture each column
// is, and the per-posture differences.
#pragma once

#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/result.hpp"
#include "engine/geometry/mesh.hpp"

namespace uvdose::cli::vernez {

// A site of the table and the uvdose zones that make it (area-weighted), with the reason.
struct Site {
  std::string_view name;                 // as python-TAMER spells the row ("Upper leg")
  std::vector<std::string_view> zones;   // MakeHuman zones (body_zones.hpp)
  std::string_view why;
};

// A posture column of the table and the uvdose posture and support that stand for it.
struct Column {
  std::string_view name;     // as python-TAMER spells the column ("Standing bowing")
  std::string posture;       // a shipped posture (engine/geometry/assets/postures)
  std::string support;       // none, chair or bench (a seat under the posture)
  std::string_view why;
};

// The 13 sites, in the table's order.
std::span<const Site> sites();
// The 5 columns, in the table's order, with the postures uvdose compares (docs/body.md says why).
std::vector<Column> default_columns();
// Published % of sky visible of site s in column c (indices into sites() and default_columns()).
double published_pct(std::size_t site, std::size_t column);
// "Top of shoulders" repeats "Upper back" value for value in the source: kept in the table, left
// out of the mean marked "without it".
bool is_duplicated_row(std::size_t site);

// Per zone: skin area (m2) and the area-weighted sum of the measure over it (F_sky or the sky
// fraction, m2).
struct ZoneSum {
  double area_m2 = 0, value_area_m2 = 0;
};
using ZoneSums = std::map<std::string, ZoneSum, std::less<>>;

// A site's area-weighted measure from its zones' sums; an error names a zone the body lacks.
Result<double> site_mean(const Site& site, const ZoneSums& zones);

// One column compared: per site uvdose % (100 x the measure), published %, and the mean absolute differences.
struct ColumnResult {
  std::vector<double> uvdose_pct, published_pct;
  double mad_all = 0;            // over the 13 sites
  double mad_without_dup = 0;    // without the duplicated "Top of shoulders" row
};
// By zone means: each site the area-weighted mean over its zones.
Result<ColumnResult> compare_column(std::size_t column, const ZoneSums& zones);
// From one measure per site (0-1, in sites()' order), however the sites were read.
Result<ColumnResult> compare_values(std::size_t column, const std::vector<double>& site_measure);

// --- Sites as dosimeter positions ---------------------------------------------------------------
// A dosimeter is a badge a few cm across worn at one point of a site, not the mean of a whole zone.
// Each site's point is a landmark vertex picked on the rest-pose body by a rule below, decided from
// anatomy and python-TAMER's names for the dosimeters of each site (docs/body.md), and the badge is the
// skin within kBadgeRadius_m of it, chosen once in the rest pose so that every posture reads the
// same skin.

// How a landmark is picked among a zone's vertices (the candidates: all of them, or those on the
// midline).
enum class Landmark {
  centre,   // the candidate nearest the zone's area-weighted centroid: the middle of the zone
  highest,  // the candidate with the largest z (the rest body stands on z = 0, up is +z)
  lowest,   // the candidate with the smallest z
};
std::string_view landmark_name(Landmark rule);

// A site's dosimeter rule: one dosimeter per zone listed (left and right for a paired site, whose
// reading is the mean of the two), its landmark picked by `landmark`.
struct Placement {
  std::string_view site;                 // as sites()
  std::vector<std::string_view> zones;   // one dosimeter in each
  Landmark landmark;
  bool midline;                          // candidates within kMidlineTolerance_m of x = 0 only
  std::string_view where;                // a few words for the tables ("top of the deltoid")
  std::string_view why;
};
// The 13 rules, in sites()' order.
std::span<const Placement> placements();

// The badge's radius: a disc 5 cm across, the order of a personal dosimeter's size (polysulphone
// badges in their holders, electronic dosimeters: a few cm), and so wider than one vertex's normal
// (the full body's quads are 1-3 cm on the trunk and limbs).
inline constexpr double kBadgeRadius_m = 0.025;
// The midline: the MakeHuman mesh is mirror-symmetric about x = 0 with its seam vertices on it; 1 cm
// also keeps a decimated body's near-midline vertices.
inline constexpr double kMidlineTolerance_m = 0.01;

// The landmark vertex of `zone` on `rest` by `rule`; an error names a missing zone or an empty
// candidate set.
Result<std::uint32_t> landmark_vertex(const geometry::Mesh& rest, std::string_view zone, Landmark rule, bool midline);

// The badge around a landmark: the skin of `rest`'s triangles within `radius_m` of the landmark
// vertex (straight-line distance) on the landmark's side (the triangle's mean vertex normal . the
// landmark's normal > 0, so that a badge on a thin part does not take the skin of its other face),
// as weights on the vertices: each triangle is cut into kBadgeSubdivision^2 sub-triangles and a
// sub-triangle whose centre is in gives its area to the three vertices by its barycentric
// coordinates. A reading is then the mean over the disc of the measure as the triangles interpolate
// it, and holds the disc's area (not a count of whole vertices, which on the thigh's 3 cm quads
// would be one vertex).
inline constexpr int kBadgeSubdivision = 8;
struct Badge {
  std::vector<std::uint32_t> vertices;  // sorted by index
  std::vector<double> weight_m2;        // the badge's skin area each vertex carries
  double area_m2 = 0;                   // their sum: the badge's area on the skin
};
Badge badge_of(const geometry::Mesh& rest, std::uint32_t landmark, double radius_m);

// One dosimeter placed on the rest body.
struct Dosimeter {
  std::size_t site = 0;        // index into sites()
  std::string zone;            // the zone its landmark was picked in
  std::uint32_t landmark = 0;  // vertex index (shared by every posture of the body)
  Badge badge;
};
// Every placement's dosimeters on `rest`, in sites()' order (paired sites give two).
Result<std::vector<Dosimeter>> place_dosimeters(const geometry::Mesh& rest, double radius_m);

// A dosimeter's reading of a per-vertex measure (indexed like the rest mesh): the mean over its
// badge weighted by its rest-pose skin area (the badge is the same skin in every posture).
double dosimeter_reading(const Dosimeter& d, std::span<const double> per_vertex);
// Per site (sites()' order), the mean of its dosimeters' readings; an error names a site without one.
Result<std::vector<double>> site_readings(const std::vector<Dosimeter>& dosimeters, std::span<const double> per_vertex);

// Parses "Column=posture[:support]" (e.g. "Seated=sitting:chair") into the column it replaces.
Result<std::pair<std::size_t, Column>> parse_choice(std::string_view text);

}  // namespace uvdose::cli::vernez
