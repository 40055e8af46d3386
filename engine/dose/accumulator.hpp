// Dose accumulated per vertex and per component (direct, diffuse, reflected) over minutes, with
// area-weighted zone means and maxima on demand, and an exact binary state for the daemon.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/result.hpp"
#include "engine/dose/neumaier.hpp"
#include "engine/dose/vertex_irradiance.hpp"
#include "engine/geometry/mesh.hpp"

namespace uvdose::dose {

enum class Component : int { direct = 0, diffuse = 1, reflected = 2 };
inline constexpr int kComponentCount = 3;

struct ComponentDoses {
  double direct_jm2 = 0;
  double diffuse_jm2 = 0;
  double reflected_jm2 = 0;
  double total_jm2() const { return direct_jm2 + diffuse_jm2 + reflected_jm2; }
};

// One zone's dose: the area-weighted mean over its vertices per component, and its hottest vertex.
struct ZoneDose {
  std::string zone;
  double area_m2 = 0;
  std::size_t vertex_count = 0;
  ComponentDoses mean;
  double max_total_jm2 = 0;
  std::size_t max_vertex = 0;  // index of the vertex with the largest total dose
};

// What a dose state is laid out over: the body topology shared by every posture of a profile.
struct DoseLayout {
  std::vector<double> vertex_area_m2;
  std::vector<std::uint16_t> vertex_zone;
  std::vector<std::string> zone_names;
};

// Reporting units of a dose (DESIGN.md section 3): SED = 100 J/m2, MED of Fitzpatrick type I..VI.
double jm2_to_sed(double dose_jm2);
double skin_type_med_jm2(int fitzpatrick_type);  // type in [1, 6]
double percent_of_med(double dose_jm2, int fitzpatrick_type);

class DoseAccumulator {
 public:
  // The layout of `mesh` (areas, zones); errors when its per-vertex arrays disagree in size,
  // a zone index is out of range, or an area is negative or not finite.
  static Result<DoseAccumulator> create(const geometry::Mesh& mesh);
  static Result<DoseAccumulator> create(DoseLayout layout);

  // Adds irradiance_wm2 x duration_s to every vertex (only where `vertex_mask` is non-zero, when
  // given: masked vertices receive exactly nothing, which is also what adding 0 does).
  // The arrays must have vertex_count() entries.
  void add(const dose::VertexIrradiance& irradiance_wm2, double duration_s,
           const std::vector<std::uint8_t>* vertex_mask = nullptr);
  // Counts a minute of zero irradiance everywhere: bit-identical to add() with zero arrays
  // (adding 0 leaves a Neumaier sum and its compensation unchanged), without touching vertices.
  void add_zero_irradiance(double duration_s);
  // Zeroes every dose (e.g. at the start of a new local day); the layout stays.
  void reset();

  std::size_t vertex_count() const { return layout_.vertex_area_m2.size(); }
  const DoseLayout& layout() const { return layout_; }
  // Same vertex count, zone names and zone of every vertex.
  bool has_topology_of(const geometry::Mesh& mesh) const;

  double vertex_dose_jm2(std::size_t vertex, Component component) const;
  ComponentDoses vertex_doses(std::size_t vertex) const;
  double exposure_s() const { return exposure_s_.value(); }  // total duration added
  std::uint64_t additions() const { return additions_; }

  std::optional<std::uint16_t> zone_index(std::string_view name) const;
  // Aggregates one zone (only its own vertices are visited).
  ZoneDose zone_dose(std::uint16_t zone) const;
  // Aggregates the named zones only, in the order given; an unknown name is an error.
  Result<std::vector<ZoneDose>> zone_doses(std::span<const std::string> zones) const;
  std::vector<ZoneDose> all_zone_doses() const;
  double total_area_m2() const;

  // Binary state, little-endian, version-tagged and checksummed; deserialize(serialize()) gives
  // back every bit (sums and their compensations), so a resumed run continues exactly.
  static constexpr std::uint32_t kFormatVersion = 1;
  std::vector<std::byte> serialize() const;
  static Result<DoseAccumulator> deserialize(std::span<const std::byte> blob);

 private:
  explicit DoseAccumulator(DoseLayout layout);
  void index_zones();

  DoseLayout layout_;
  std::vector<std::vector<std::uint32_t>> zone_vertices_;  // derived from the layout
  // Structure of arrays: per component, the running sums and their compensations, J/m2.
  std::vector<double> sum_jm2_[kComponentCount];
  std::vector<double> compensation_jm2_[kComponentCount];
  NeumaierSum exposure_s_;
  std::uint64_t additions_ = 0;
};

}  // namespace uvdose::dose
