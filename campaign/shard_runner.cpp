// The shard runner: lock, skip when done, check the hash against the inputs as they are now, run
// the expose job into a temporary folder, flush it, move it into place, record the run.
#include "campaign/shard_runner.hpp"

#include <unistd.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <chrono>
#include <filesystem>
#include <limits>
#include <sstream>

#include "common/atomic_file.hpp"
#include "common/parse_number.hpp"
#include "campaign/shard_hash.hpp"
#include "campaign/shard_state.hpp"
#include "common/version.hpp"
#include "engine/exposure/mannequin_provider.hpp"
#include "common/parse_error.hpp"
#include "store/sqlite.hpp"

namespace uvdose::campaign {
namespace {

namespace fs = std::filesystem;

std::string host_name() {
  char name[256] = {};
  return ::gethostname(name, sizeof name - 1) == 0 ? std::string(name) : std::string("?");
}

// Every regular file of a folder flushed, then the folder: its results are on disk before the
// rename makes them visible.
Status flush_folder(const std::string& dir) {
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file())
      if (auto s = fsync_path(it->path().string()); !s) return s;
  if (ec) return make_error(dir + ": cannot list: " + ec.message());
  return fsync_path(dir);
}

std::vector<std::string> file_names(const std::string& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file()) names.push_back(it->path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// Temporary folders of earlier runs of this shard (killed midway): only called with the lock held.
void remove_leftovers(const ShardPaths& p, std::ostream& err) {
  std::error_code ec;
  const fs::path parent = fs::path(p.dir).parent_path();
  const std::string prefix = fs::path(p.temp_prefix).filename().string();
  std::vector<fs::path> old;
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().filename().string().rfind(prefix, 0) == 0) old.push_back(it->path());
  for (const auto& path : old) {
    err << "uvdose campaign run-shard: removing " << path.string() << " (left by an interrupted run)\n";
    fs::remove_all(path, ec);
  }
}

const StationSource* find_station(const Campaign& c, const std::string& id) {
  for (const auto& s : c.stations)
    if (s.id == id) return &s;
  return nullptr;
}
const ProfileEntry* find_profile(const Campaign& c, const std::string& id) {
  for (const auto& p : c.profiles)
    if (p.id == id) return &p;
  return nullptr;
}

}  // namespace

Result<int> shard_index(const std::optional<std::string>& argument, const char* env, std::size_t count,
                        const std::string& manifest_path) {
  std::string text, from;
  if (argument) {
    text = *argument, from = "INDEX";
  } else if (env != nullptr) {
    text = env, from = "SLURM_ARRAY_TASK_ID";
  } else {
    return make_error("no shard index: give INDEX or run as a Slurm array task (SLURM_ARRAY_TASK_ID is not set)");
  }
  const auto parsed = parse_integer(text, std::numeric_limits<long long>::min(), std::numeric_limits<long long>::max());
  if (!parsed) return make_error(from + " '" + text + "' is not a shard index (a whole number)");
  const long long value = *parsed;
  if (value < 0 || value >= static_cast<long long>(count))
    return make_error(fmt::format("{} {} is outside the shards of {} (0 to {})", from, value, manifest_path, count - 1));
  return static_cast<int>(value);
}

Result<cli::ExposeOptions> shard_expose_options(const Campaign& c, const Shard& shard, const std::string& out_dir) {
  const StationSource* station = find_station(c, shard.station);
  if (!station) return make_error(fmt::format("shard {}: station '{}' is not in {}", shard.id, shard.station, c.file));
  const ProfileEntry* profile = find_profile(c, shard.profile);
  if (!profile) return make_error(fmt::format("shard {}: profile '{}' is not in {}", shard.id, shard.profile, c.file));
  cli::ExposeOptions o;
  o.profile_path = profile->path;
  if (station->database.empty()) o.inputs = shard.inputs;
  else o.database_path = station->database;
  if (auto s = cli::resolve(station->archive, o.reader, o.period); !s) return make_error("station " + station->id + ": " + s.message());
  o.period = {shard.from_utc, shard.to_utc};
  o.report = true;
  o.station_path = station->station_config;
  o.profile_time_zone = station->profile_time_zone;
  o.site = station->site;
  o.out_dir = out_dir;
  auto unit = sky::parse_irradiance_unit(station->archive.unit);
  if (!unit) return make_error("station " + station->id + ": unit: " + unit.message());
  o.unit = *unit;
  o.time_is_end = station->archive.time_is == "end";
  o.use_file_sun = station->archive.use_file_sun;
  o.mu_min = c.engine.mu_min;
  o.albedo = station->albedo.value_or(c.engine.albedo);
  o.diffuse_fraction = station->diffuse_fraction;
  o.zones = c.engine.zones;
  o.direct_table_step_deg = c.engine.direct_table_step_deg;
  o.sky_model = c.engine.sky_model;
  return o;
}

int run_shard(const Manifest& m, int index, const std::string& runner, std::ostream& out, std::ostream& err) {
  const Shard& shard = m.shards.at(static_cast<std::size_t>(index));
  const ShardPaths paths = shard_paths(m, shard);
  const std::string name = fmt::format("shard {} ({})", index, shard.id);
  auto fail = [&](const std::string& message) {
    err << "uvdose campaign run-shard: " << name << ": " << message << "\n";
    return 1;
  };
  std::error_code ec;
  fs::create_directories(fs::path(paths.dir).parent_path(), ec);
  if (ec) return fail(fs::path(paths.dir).parent_path().string() + ": cannot create: " + ec.message());

  // One process per shard at a time: a second one waits, then finds the shard done.
  auto lock = ShardLock::acquire(paths.lock, false);
  if (!lock) return fail(lock.message());
  if (!lock->held()) {
    err << "uvdose campaign run-shard: " << name << ": another process is running it; waiting for it\n";
    lock = ShardLock::acquire(paths.lock, true);
    if (!lock) return fail(lock.message());
  }
  if (shard_status(m, shard).state == ShardState::done) {
    out << name << ": done already (hash " << shard.hash << "), skipped\n";
    return 0;
  }
  remove_leftovers(paths, err);
  // From here on a failure leaves a record of why, for status and merge.
  auto record_failure = [&](const std::string& message) {
    nlohmann::ordered_json j = {{"index", index}, {"id", shard.id}, {"hash", shard.hash}, {"error", message},
                                {"host", host_name()}, {"runner", runner}};
    if (auto s = write_file_atomically(paths.failure, j.dump(1) + "\n"); !s) err << "uvdose campaign run-shard: " << s.message() << "\n";
    return fail(message);
  };

  auto campaign = load_campaign(m.campaign_file);
  if (!campaign) return record_failure(campaign.message());
  if (campaign->output_dir != m.output_dir)
    return record_failure(fmt::format("{} writes to {}, the manifest to {}: run `uvdose campaign plan` again",
                                      m.campaign_file, campaign->output_dir, m.output_dir));
  // The hash of what the shard depends on now: a changed input, profile or setting, or a manifest
  // edited by hand, is refused rather than computed under the old hash.
  {
    const StationSource* station = find_station(*campaign, shard.station);
    const ProfileEntry* profile = find_profile(*campaign, shard.profile);
    if (!station || !profile)
      return record_failure(fmt::format("{}: line {}: station '{}' or profile '{}' is not in {}", m.path, index + 2,
                                        shard.station, shard.profile, m.campaign_file));
    FileHashes memo;
    auto now = shard_hash(*campaign, *station, *profile, shard.from_utc, shard.to_utc, shard.inputs, memo);
    if (!now) return record_failure(now.message());
    if (*now != shard.hash)
      return record_failure(fmt::format("{}: line {}: hash {} is not that of the shard's inputs and settings now ({}): an "
                                        "input, the profile or the campaign changed, or the manifest was edited; run "
                                        "`uvdose campaign plan` again",
                                        m.path, index + 2, shard.hash, *now));
  }
  const std::string temp = unique_temporary_name(paths.dir);  // starts with paths.temp_prefix
  auto options = shard_expose_options(*campaign, shard, temp);
  if (!options) return record_failure(options.message());
  // The body as `uvdose expose` builds it (its ground side sized by the shard's albedo), and the
  // budget's figures of it: the one place that loads the profile for that.
  auto provider = exposure::mannequin_body_provider(cli::body_for_run(*options, campaign->engine.body, campaign->engine.ground_directions));
  if (!provider) return record_failure(provider.message());
  cli::ExposeDependencies deps;
  deps.bodies = std::move(*provider);

  const auto started = std::chrono::steady_clock::now();
  std::ostringstream job_err;
  int code = 1;
  // A shard's input that cannot be read fails that shard (recorded, the others run on); a
  // programmer's error is not caught here and stops the run in main().
  try {
    code = cli::run_expose(*options, deps, out, job_err);
  } catch (const ParseError& e) {
    job_err << e.what() << "\n";
  } catch (const std::filesystem::filesystem_error& e) {
    job_err << e.what() << "\n";
  } catch (const store::SqliteError& e) {
    job_err << e.what() << "\n";
  }
  err << job_err.str();
  if (code != 0) {
    fs::remove_all(temp, ec);
    std::string message = job_err.str();
    while (!message.empty() && message.back() == '\n') message.pop_back();
    return record_failure(message.empty() ? "the expose job failed" : message);
  }
  nlohmann::ordered_json record = {{"index", index},           {"id", shard.id},           {"hash", shard.hash},
                                   {"station", shard.station}, {"profile", shard.profile}, {"from", shard.from_date},
                                   {"to", shard.to_date},      {"uvdose_version", kVersion}, {"files", file_names(temp)}};
  if (auto s = flush_folder(temp); !s) return record_failure(s.message());
  if (auto s = write_file_atomically(temp + "/" + kShardRecordName, record.dump(1) + "\n"); !s) return record_failure(s.message());
  // Results of other inputs (a re-plan changed the hash) make way for these.
  std::string old;
  if (fs::exists(paths.dir)) {
    old = paths.dir + ".old." + std::to_string(::getpid());
    if (auto s = rename_durably(paths.dir, old); !s) return record_failure(s.message());
  }
  if (auto s = rename_durably(temp, paths.dir); !s) return record_failure(s.message());
  if (!old.empty()) fs::remove_all(old, ec);
  fs::remove(paths.failure, ec);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  nlohmann::ordered_json run = {{"index", index}, {"hash", shard.hash}, {"host", host_name()}, {"runner", runner},
                                {"seconds", std::round(seconds * 1000) / 1000}};
  if (auto s = write_file_atomically(paths.run, run.dump(1) + "\n"); !s) err << "uvdose campaign run-shard: " << s.message() << "\n";
  out << fmt::format("{}: done in {:.1f} s -> {}\n", name, seconds, paths.dir);
  return 0;
}

}  // namespace uvdose::campaign
