// A campaign (issue 16): stations (each an archive source and a site), activity profiles, a period,
// the output folder, the engine's settings and the cluster's. Read strictly from TOML: every error
// names the file, the line and the key; paths are relative to the campaign file.
#pragma once

#include <date/date.h>

#include <optional>
#include <string>
#include <vector>

#include "common/result.hpp"
#include "archive/archive_reader.hpp"
#include "expose/archive_options.hpp"
#include "engine/exposure/mannequin_provider.hpp"
#include "engine/sky/sky_model.hpp"

namespace uvdose::campaign {

struct StationSource {
  std::string id;                      // [A-Za-z0-9_-]+, unique: names shards and output folders
  std::vector<std::string> files;      // archive files, directories or globs (absolute); or
  std::string database;                // a uvdosed database (absolute)
  cli::ArchiveCliOptions archive;      // format, unit, time_is, columns, ... as `uvdose expose`
  std::string station_config;          // a uvdosed TOML whose [station] places the sun, or
  std::optional<archive::FilePosition> site;  // latitude_deg, longitude_deg, elevation_m
  std::optional<double> albedo;        // the station's ground albedo (else the engine's)
  std::optional<double> diffuse_fraction;
  std::string profile_time_zone;       // every profile's zone at this station (IANA); empty: each profile's own
  int line = 0;                        // where it is in the campaign file
};

struct ProfileEntry {
  std::string id;    // the file's stem: names shards and output folders
  std::string path;  // absolute
};

struct EngineSettings {
  exposure::MannequinBodySettings body;  // body, resolution, directions, threads, cache_dir
  double mu_min = 0.05;
  double albedo = 0.03;
  double direct_table_step_deg = 0.5;
  sky::SkyModel sky_model = sky::SkyModel::isotropic;  // as `uvdose expose --sky-model`
  std::vector<std::string> zones;  // empty: all
  // The view factors' ground side (visibility::SkySampling::ground_directions); 0: from the largest
  // albedo a shard stands on (visibility::ground_directions_for).
  int ground_directions = 0;
};

struct SlurmSettings {
  int max_parallel = 0;  // the %M of --array (0: no limit)
  std::string partition, account;
  std::vector<std::string> modules;       // `module load` lines of the batch script
  std::vector<std::string> sbatch_extra;  // further #SBATCH lines, as given ("--qos=short")
  double time_limit_factor = 3.0;         // the limit is this times the modelled shard time
  int min_time_limit_min = 10;
  std::optional<double> seconds_per_profile_year;  // overrides the measured model
  std::optional<int> memory_mb;                    // overrides the measured model
};

struct Campaign {
  std::string file;        // absolute path of the campaign file
  std::string name;
  std::string output_dir;  // absolute
  date::year_month_day from{}, to{};  // [from, to): the profiles' local dates
  int years_per_shard = 0;            // 0: from the cost model (shards of at least min_shard_seconds)
  double min_shard_seconds = 300;
  std::vector<StationSource> stations;
  std::vector<ProfileEntry> profiles;
  EngineSettings engine;
  SlurmSettings slurm;
};

Result<Campaign> load_campaign(const std::string& path);

// 1 to `max_size` of A-Z a-z 0-9 _ - (and '.' when `dots`): names of stations, profiles, shards,
// which become folder names.
bool is_identifier(std::string_view text, bool dots = false, std::size_t max_size = 64);
Result<Campaign> parse_campaign(std::string_view toml_text, const std::string& file);

}  // namespace uvdose::campaign
