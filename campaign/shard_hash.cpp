// Shard hashes: a ContentHash over a fixed sequence of tagged parts.
#include "campaign/shard_hash.hpp"

#include <nlohmann/json.hpp>

#include "common/content_hash.hpp"
#include "campaign/manifest.hpp"
#include "common/version.hpp"

namespace uvdose::campaign {
namespace {

Result<std::string> file_hash(const std::string& path, FileHashes& memo) {
  if (auto it = memo.find(path); it != memo.end()) return it->second;
  ContentHash h;
  if (auto s = h.file(path); !s) return s.error();
  return memo[path] = h.hex();
}

}  // namespace

std::string shard_settings_text(const Campaign& c, const StationSource& s) {
  const cli::ArchiveCliOptions& a = s.archive;
  nlohmann::ordered_json j = {
      {"format", a.format}, {"unit", a.unit}, {"time_is", a.time_is}, {"time_zone", a.time_zone},
      {"columns", a.columns}, {"weighting", a.weighting}, {"max_step_min", a.max_step_min},
      {"use_file_sun", a.use_file_sun}, {"source", s.database.empty() ? "files" : "database"},
      {"site", s.site ? nlohmann::ordered_json{s.site->latitude_deg, s.site->longitude_deg, s.site->elevation_m}
                      : nlohmann::ordered_json(nullptr)},
      {"albedo", s.albedo.value_or(c.engine.albedo)},
      {"diffuse_fraction", s.diffuse_fraction ? nlohmann::ordered_json(*s.diffuse_fraction) : nlohmann::ordered_json(nullptr)},
      {"body", std::string(to_string(c.engine.body.body))}, {"resolution", c.engine.body.resolution}, {"height_m", c.engine.body.height_m},
      {"build", c.engine.body.build}, {"directions", c.engine.body.visibility.directions},
      {"mu_min", c.engine.mu_min}, {"direct_table_step_deg", c.engine.direct_table_step_deg}, {"zones", c.engine.zones}};
  // Only when given, so that the shards of campaigns planned before the key keep their hashes.
  if (!s.profile_time_zone.empty()) j["profile_time_zone"] = s.profile_time_zone;
  if (c.engine.sky_model != sky::SkyModel::isotropic) j["sky_model"] = std::string(sky::to_string(c.engine.sky_model));
  if (c.engine.ground_directions > 0) j["ground_directions"] = c.engine.ground_directions;
  return j.dump();
}

Result<std::string> shard_hash(const Campaign& c, const StationSource& s, const ProfileEntry& p,
                               std::chrono::sys_seconds from_utc, std::chrono::sys_seconds to_utc,
                               const std::vector<std::string>& inputs, FileHashes& memo) {
  ContentHash h;
  h.text("uvdose campaign shard");
  h.value(std::int32_t(kManifestVersion));
  h.text(kVersion);
  h.text(shard_settings_text(c, s));
  h.text(utc_text(from_utc));
  h.text(utc_text(to_utc));
  auto part = [&](const std::string& tag, const std::string& path) -> Status {
    auto fh = file_hash(path, memo);
    if (!fh) return fh.error();
    h.text(tag);
    h.text(*fh);
    return Ok{};
  };
  if (auto st = part("profile", p.path); !st) return st.error();
  if (!s.station_config.empty())
    if (auto st = part("station", s.station_config); !st) return st.error();
  h.value(std::uint64_t(inputs.size()));
  for (const std::string& f : inputs)
    if (auto st = part("input", f); !st) return st.error();
  return h.hex();
}

}  // namespace uvdose::campaign
