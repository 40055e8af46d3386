// Activity profiles: who is outside when (a schedule of periods in an IANA zone's local time),
// in which posture(s) and orientation, with which protections, and the person's skin type.
// Parsed from TOML (docs/profiles.md); every value remembers its file and line for later errors.
#pragma once

#include <array>
#include <chrono>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <date/date.h>

#include "common/result.hpp"
#include "common/time_zone.hpp"
#include "engine/visibility/occluder.hpp"

namespace uvdose::profile {

// Where a value came from, for errors raised after parsing (e.g. a zone the body lacks).
struct SourceRef {
  std::string file;
  int line = 0;
  std::string key;  // dotted path, e.g. "period[2].clothing[0].zones"
  std::string where() const;  // "file:line: key"
};

struct PostureShare {
  std::string posture;  // a posture name the body provider knows ("standing", "sitting", ...)
  double weight = 1;    // fraction of the period's time, normalised so a period's shares sum to 1
};

enum class OrientationMode { fixed, facing_sun, back_to_sun, random };
std::string_view to_string(OrientationMode mode);

struct Orientation {
  OrientationMode mode = OrientationMode::random;
  double bearing_deg = 0;  // fixed: the direction the body faces, clockwise from north
  int bearings = 16;       // random: K evenly spaced bearings averaged each minute
};

// A garment: covers a fraction of each listed zone and transmits 1/UPF of the UV there.
// Zone patterns are exact names or a prefix ending in '*' ("forearm*").
struct Clothing {
  std::vector<std::string> zones{};
  std::string garment{};               // the catalogue name or the file's label (may be empty)
  double coverage = 1;                 // fraction of each zone's area covered, [0, 1]
  std::optional<double> upf{};         // empty: opaque (boots, gloves): transmits nothing
  std::optional<visibility::Occluder> brim{};  // a catalogue hat's brim (added to the occluders)
  SourceRef source{};
};

// Sunscreen on some zones. Effective SPF = SPF x efficacy (the labelled SPF assumes 2 mg/cm2;
// real use applies less). Each application protects fully for `lasts` and not at all afterwards;
// applications happen at `applied_at` local times and every `reapply_every` after the first.
struct Sunscreen {
  std::vector<std::string> zones{};
  double spf = 30;
  double efficacy = 0.5;                          // (0, 1]: fraction of the labelled SPF achieved
  std::vector<std::chrono::minutes> applied_at{};   // local times of day, ascending
  std::optional<std::chrono::minutes> reapply_every{};
  std::chrono::minutes lasts{120};
  SourceRef source{};
};

enum Weekday : unsigned { kSunday = 0, kMonday, kTuesday, kWednesday, kThursday, kFriday, kSaturday };

struct Period {
  std::string name;
  std::chrono::minutes start{0};  // local time of day, inclusive
  std::chrono::minutes end{0};    // local time of day, exclusive; at most 24:00
  std::array<bool, 7> weekdays{true, true, true, true, true, true, true};  // indexed by Weekday
  std::array<bool, 12> months{true, true, true, true, true, true, true, true, true, true, true, true};
  std::vector<PostureShare> postures;  // weights sum to 1
  Orientation orientation;
  std::vector<Clothing> clothing;
  std::optional<Sunscreen> sunscreen;
  std::vector<visibility::Occluder> occluders;  // hats move with the body; parasols and walls do not
  std::optional<double> albedo;  // ground where the person is, overrides the station's E_r
  // What a seated posture sits on: "chair" (default for "sitting"), "bench", "none"; "ground" for
  // postures on the ground. Supports are fitted per posture (ProfileExposure::create).
  std::optional<std::string> support;
  SourceRef support_source;
  SourceRef source;              // the [[period]] table
  SourceRef postures_source;
};

struct Profile {
  std::string name;
  std::string description;
  std::string file;
  const TimeZone* zone = nullptr;  // schedules and the local day of daily doses
  std::string timezone;            // the zone's name, after ProfileClock (never "station")
  std::string timezone_written;    // what the file says ("station", "Europe/Zurich")
  int skin_type = 2;  // Fitzpatrick I..VI as 1..6
  std::vector<Period> periods;

  // The period in force at the UTC instant `utc` (nullptr when the person is indoors): the one
  // whose local [start, end) contains the local wall-clock time, on a listed weekday and month.
  // Local time follows DST: on a spring-forward day the skipped hour never happens; on a
  // fall-back day the repeated hour happens twice.
  const Period* active_period(std::chrono::sys_seconds utc) const;
  std::optional<std::size_t> active_period_index(std::chrono::sys_seconds utc) const;
  // Local date (the "day" of a daily dose) of a UTC instant.
  date::local_days local_day(std::chrono::sys_seconds utc) const;
};

// Where a profile's clock comes from besides its own `timezone`: a profile may say
// `timezone = "station"` (the station's zone, or the archive site's), and a run may impose a zone
// on every profile (`uvdose expose --profile-time-zone`, a campaign station's profile_time_zone).
struct ProfileClock {
  std::string station_zone;   // IANA name "station" means; empty: no zone is known here
  std::string station_from;   // what gave it, for errors ("[station] of uvdosed.toml")
  std::string override_zone;  // replaces the file's zone; empty: none
};

// Parses a profile from TOML text; `file` names it in errors ("file:line: key: what").
// Unknown keys are errors, so are overlapping periods.
Result<Profile> parse_profile(std::string_view toml_text, const std::string& file, const ProfileClock& clock = {});
Result<Profile> load_profile(const std::string& path, const ProfileClock& clock = {});

// Sunscreen transmission (1 = none) at a UTC instant, for a profile's zone (DST-aware: an
// application at a local time is placed at the UTC instant it denotes that day).
double sunscreen_transmission(const Sunscreen& sunscreen, const TimeZone& zone,
                              std::chrono::sys_seconds utc);

// Clothing transmission of one garment over a zone: (1 - coverage) + coverage / UPF.
double clothing_transmission(const Clothing& clothing);

// True when `pattern` ("nose", "forearm*") names `zone`.
bool zone_matches(std::string_view pattern, std::string_view zone);
// The largest ground albedo the profile's periods stand on, `station_albedo` where none says
// (what sizes the view factors' ground side: visibility::ground_directions_for).
double largest_albedo(const Profile& profile, double station_albedo);

}  // namespace uvdose::profile
