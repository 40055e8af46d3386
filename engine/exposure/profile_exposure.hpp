// ProfileExposure: one profile's dose, minute by minute. Finds the active period, evaluates the
// posed bodies of its posture mix at its bearings, applies clothing and sunscreen, and adds the
// minute's dose to accumulators. `uvdose expose` and the daemon both go through add_minute.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "common/result.hpp"
#include "engine/dose/accumulator.hpp"
#include "engine/exposure/direct_table.hpp"
#include "engine/exposure/posed_body.hpp"
#include "engine/profile/profile.hpp"
#include "engine/sky/components.hpp"
#include "engine/sky/sky_model.hpp"

namespace uvdose::exposure {

// Builds (or fetches) the posed body of a named posture with the given occluders, through
// PosedBody::build on the geometry side. Every posture of one profile must share one topology
// (vertex count, zone of each vertex): the mannequin is one mesh posed by joint angles.
using BodyProvider =
    std::function<Result<std::shared_ptr<const PosedBody>>(const std::string& posture, const std::vector<Occluder>& occluders)>;

// A stable text key of a posture and occluder set (the provider cache key).
std::string body_key(const std::string& posture, const std::vector<Occluder>& occluders);

// Wraps a provider so each (posture, occluders) is built once.
BodyProvider caching_provider(BodyProvider provider);

// Offset of the K evenly spaced bearings in orientation mode `random` for a minute, in
// [0, 360/K): a Weyl sequence of the minute index, so the offsets fill the gaps between the K
// bearings over successive minutes and a resumed run draws the very same offsets. `rotation` in
// [0, 1) turns every offset by that fraction of 360/K (0: the offsets as always).
double random_bearing_offset_deg(std::chrono::sys_seconds minute_start_utc, int bearings, double rotation = 0);
// The rotation of a bearing seed (ExposureOptions::bearing_seed): 0 for seed 0, else in (0, 1).
double bearing_rotation(std::uint64_t seed);

// The zenith step of the direct-beam tables that uvdosed and `uvdose expose` use unless told
// otherwise (ExposureOptions itself defaults to exact ray casts). docs/performance.md gives its cost.
inline constexpr double kDefaultDirectTableStepDeg = 0.5;

struct ExposureOptions {
  std::vector<std::string> zones_read{};  // zones whose per-minute increments are reported; empty: all
  // Per-minute zone increments in MinuteOutcome (the daemon stores them); a caller that reads
  // only its accumulators (uvdose expose) turns them off and no zone is aggregated per minute.
  bool report_increments = true;
  // Skip work that cannot change the result: minutes with no irradiance, fully covered vertices,
  // and K bearings when only bearing-invariant diffuse and reflected light is present.
  // Tests turn it off to check that the results agree.
  bool shortcuts = true;
  // > 0: the direct beam of orientation modes random, facing_sun and back_to_sun comes from a
  // DirectTable with nodes every `direct_table_step_deg` of sun zenith (per posture; not with
  // world-fixed occluders, where the sun's azimuth matters). 0: K direct ray casts every minute.
  // The cost of each step in accuracy is measured in docs/performance.md.
  double direct_table_step_deg = 0;
  // The diffuse sky's radiance distribution (engine/sky/sky_model.hpp). Anisotropic skies cost no
  // ray: the zenith gradient uses the view factors' moment, the aureole the direct beam's factor.
  sky::SkyModel sky_model = sky::SkyModel::isotropic;
  // 0: the random bearings' offsets as always. Else every offset (exact casts and table nodes alike)
  // is turned by bearing_rotation(seed): another draw of the same stratified estimator, which the
  // uncertainty Monte Carlo (`expose --uncertainty-runs`) uses to sample the bearing term.
  std::uint64_t bearing_seed = 0;
};

struct MinuteInput {
  std::chrono::sys_seconds minute_start_utc{};  // the minute [start, start + 60 s)
  sky::Components components{};
  SunGeometry sun{};  // at the middle of the minute
};

struct ZoneIncrement {
  std::uint16_t zone = 0;
  dose::ComponentDoses mean_jm2;  // this minute's area-weighted mean dose over the zone
};

struct MinuteOutcome {
  std::optional<std::size_t> period;  // index of the period in force (empty: indoors)
  bool dosed = false;                 // the minute was added to the accumulators
  double sunscreen_transmission = 1;  // in force this minute (1: none)
  int irradiance_calls = 0;           // PosedBody::irradiance evaluations made (table fills included)
  int table_lookups = 0;              // postures whose direct beam came from a DirectTable
  std::vector<ZoneIncrement> zone_increments;  // for the zones read, when dosed
};

class ProfileExposure {
 public:
  static constexpr double kMinuteS = 60.0;

  // Builds the posed bodies of every period (through `provider`, once per posture and occluder
  // set) and resolves zone patterns against them. Errors name the profile file, line and key.
  static Result<ProfileExposure> create(profile::Profile profile, BodyProvider provider, ExposureOptions options = {});

  const profile::Profile& profile() const { return profile_; }
  const dose::DoseLayout& layout() const { return layout_; }
  // The body of the first period's first posture: the topology doses are laid out on.
  const PosedBody& reference_body() const { return *reference_body_; }
  // The posture the reference body is in (the first period's first posture): the maps show it.
  const std::string& reference_posture() const { return reference_posture_; }
  // The posture a period's body takes most of the time (the heaviest of its posture mix), on the
  // reference topology: what a viewer shows while the period is in force. period < periods count.
  std::shared_ptr<const PosedBody> main_body_of_period(std::size_t period) const;
  std::size_t period_count() const { return periods_.size(); }
  const std::vector<std::uint16_t>& zones_read() const { return zones_read_; }
  // What create found doubtful but not wrong (a zone left bare between covered zones); also logged.
  const std::vector<std::string>& warnings() const { return warnings_; }

  // Memory held by the filled nodes of this profile's direct-beam tables.
  std::size_t direct_table_bytes() const;
  // The direct-beam tables a sunlit minute reads (those of the period in force: one per posture;
  // none indoors, or when the period casts its own rays): what engine/pipeline's TableWarmer fills
  // ahead of the loop. The tables are safe to fill from another thread (direct_table.hpp).
  std::vector<std::shared_ptr<DirectTable>> direct_tables_at(std::chrono::sys_seconds minute_start_utc) const;

  dose::DoseAccumulator new_accumulator() const;
  // A restored state fits this profile's bodies (same layout).
  Status check_state(const dose::DoseAccumulator& state) const;

  // Adds one minute to each accumulator (all laid out by new_accumulator or checked by
  // check_state). Minutes indoors or flagged kFlagMissing add nothing.
  MinuteOutcome add_minute(const MinuteInput& minute, std::span<dose::DoseAccumulator* const> accumulators);
  MinuteOutcome add_minute(const MinuteInput& minute, dose::DoseAccumulator& accumulator);

  // The bearings (degrees clockwise from north) and weights a period's orientation mode
  // evaluates for a minute; weights sum to 1.
  static std::vector<std::pair<double, double>> bearings(const profile::Orientation& orientation, const SunGeometry& sun,
                                                         std::chrono::sys_seconds minute_start_utc, double rotation = 0);

 private:
  struct PreparedPeriod {
    std::vector<std::pair<std::shared_ptr<const PosedBody>, double>> bodies;  // posture mix
    std::vector<double> clothing_transmission;      // per vertex
    std::vector<std::uint8_t> sunscreen_vertex;     // per vertex: sunscreen applies
    std::vector<std::uint8_t> work_mask;            // per vertex: 0 when fully covered
    bool any_fully_covered = false;
    bool world_fixed_occluders = false;             // a parasol or wall: bearing matters for all light
    std::vector<std::shared_ptr<DirectTable>> direct_tables;  // per body; empty: direct rays per minute
  };

  // The minute's per-vertex irradiance of the period's posture mix into combined_ (see the .cpp).
  // `sky_no_aureole`: the diffuse sky without its circumsolar term, which add_minute takes from the
  // combined direct beam afterwards (it has the beam's factor, so it needs no ray and no bearing loop).
  void combine_with_tables(const SunGeometry& sun, const sky::Components& components, const sky::DiffuseSky& sky_no_aureole,
                           const PreparedPeriod& prepared, const std::vector<std::uint8_t>* mask, MinuteOutcome& outcome);
  void combine_bearings(const MinuteInput& minute, const sky::Components& components, const sky::DiffuseSky& sky_no_aureole,
                        const profile::Period& period, const PreparedPeriod& prepared,
                        const std::vector<std::uint8_t>* mask, MinuteOutcome& outcome);

  // The table of one body, orientation and mask, shared by the periods that agree on all three.
  std::shared_ptr<DirectTable> direct_table_for(const std::shared_ptr<const PosedBody>& body,
                                                const profile::Orientation& orientation,
                                                const std::vector<std::uint8_t>& mask, double step_deg);

  ProfileExposure() = default;

  profile::Profile profile_;
  ExposureOptions options_;
  std::shared_ptr<const PosedBody> reference_body_;
  std::string reference_posture_;
  dose::DoseLayout layout_;
  std::vector<PreparedPeriod> periods_;
  std::vector<std::uint16_t> zones_read_;
  std::vector<std::string> warnings_;
  std::vector<std::vector<std::uint32_t>> zone_vertices_;
  std::vector<double> zone_area_m2_;
  std::map<std::string, std::shared_ptr<DirectTable>> direct_tables_;  // by body, orientation, mask
  // Scratch buffers reused every minute (no allocation in the minute loop).
  VertexIrradiance evaluated_, combined_;
};

}  // namespace uvdose::exposure
