// The minute step of a profile's exposure: period lookup, posture mix x bearings through
// PosedBody::irradiance, protections, and the addition of E x 60 s to the accumulators.
#include "engine/exposure/profile_exposure.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <sstream>

#include <spdlog/spdlog.h>

#include "engine/geometry/body_posture.hpp"

namespace uvdose::exposure {

std::string body_key(const std::string& posture, const std::vector<Occluder>& occluders) {
  std::ostringstream s;
  s.precision(17);
  s << posture;
  for (const auto& o : occluders) {
    s << "|" << static_cast<int>(o.kind) << "," << o.brim_width_m << "," << o.radius_m << "," << o.height_m << ","
      << o.distance_m << "," << o.bearing_deg << "," << o.width_m << "," << o.mesh_path.size() << ":" << o.mesh_path;
  }
  return s.str();
}

BodyProvider caching_provider(BodyProvider provider) {
  // The daemon's loop and its HTTP replays share one provider. The lock is held while a body
  // builds, so two callers asking for one body build it once (and the posed bodies are const).
  struct Cache {
    std::mutex mutex;
    std::map<std::string, std::shared_ptr<const PosedBody>> bodies;
  };
  auto cache = std::make_shared<Cache>();
  return [provider = std::move(provider), cache](const std::string& posture,
                                                 const std::vector<Occluder>& occluders)
             -> Result<std::shared_ptr<const PosedBody>> {
    const std::string key = body_key(posture, occluders);
    std::lock_guard lock(cache->mutex);
    if (auto it = cache->bodies.find(key); it != cache->bodies.end()) return it->second;
    auto built = provider(posture, occluders);
    if (!built) return built.error();
    cache->bodies.emplace(key, *built);
    return *built;
  };
}

double random_bearing_offset_deg(std::chrono::sys_seconds minute_start_utc, int bearings, double rotation) {
  const auto minute_index = static_cast<std::uint64_t>(
      std::chrono::floor<std::chrono::minutes>(minute_start_utc).time_since_epoch().count());
  const double fraction = rotation > 0 ? std::fmod(weyl_fraction(minute_index) + rotation, 1.0) : weyl_fraction(minute_index);
  return fraction * (360.0 / bearings);
}

double bearing_rotation(std::uint64_t seed) {
  if (seed == 0) return 0;
  // splitmix64 of the seed: neighbouring seeds give unrelated rotations.
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return std::max(static_cast<double>(z >> 11) * 0x1.0p-53, 0x1.0p-53);
}

std::vector<std::pair<double, double>> ProfileExposure::bearings(const profile::Orientation& orientation,
                                                                 const SunGeometry& sun,
                                                                 std::chrono::sys_seconds minute_start_utc, double rotation) {
  using profile::OrientationMode;
  switch (orientation.mode) {
    case OrientationMode::fixed: return {{orientation.bearing_deg, 1.0}};
    case OrientationMode::facing_sun: return {{std::fmod(sun.azimuth_deg + 360.0, 360.0), 1.0}};
    case OrientationMode::back_to_sun: return {{std::fmod(sun.azimuth_deg + 180.0, 360.0), 1.0}};
    case OrientationMode::random: break;
  }
  const int k = orientation.bearings;
  const double offset = random_bearing_offset_deg(minute_start_utc, k, rotation);
  std::vector<std::pair<double, double>> out;
  out.reserve(static_cast<std::size_t>(k));
  for (int i = 0; i < k; ++i) out.emplace_back(offset + i * (360.0 / k), 1.0 / k);
  return out;
}

namespace {

std::string zone_list(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// Zone indices named by `patterns`; a pattern that names nothing is an error at `source`.
Result<std::vector<std::uint16_t>> resolve_zones(const std::vector<std::string>& patterns,
                                                 const std::vector<std::string>& zone_names,
                                                 const profile::SourceRef& source) {
  std::vector<std::uint16_t> out;
  for (const auto& pattern : patterns) {
    bool any = false;
    for (std::size_t z = 0; z < zone_names.size(); ++z) {
      if (profile::zone_matches(pattern, zone_names[z])) {
        any = true;
        if (std::find(out.begin(), out.end(), z) == out.end()) out.push_back(static_cast<std::uint16_t>(z));
      }
    }
    if (!any)
      return make_error(source.where() + ".zones: '" + pattern + "' names no zone of the body (zones: " +
                        zone_list(zone_names) + ")");
  }
  return out;
}

// A posture that sits on a seat (its file's `support` is chair or bench: sitting, sitting_reading):
// the profile's support (the posture's own unless the profile says otherwise) goes under it. Other
// postures take no seat; a period whose support is a seat needs a seated posture.
bool sits_on_a_seat(const std::string& posture) {
  const auto s = geometry::shipped_posture_support(posture);
  return s == geometry::Support::chair || s == geometry::Support::bench;
}

std::function<Result<std::vector<Occluder>>(const std::string&)> posture_occluders(const profile::Period& period) {
  const bool any_seated = std::any_of(period.postures.begin(), period.postures.end(),
                                      [](const profile::PostureShare& s) { return sits_on_a_seat(s.posture); });
  return [&period, any_seated](const std::string& posture) -> Result<std::vector<Occluder>> {
    std::vector<Occluder> out = period.occluders;
    const std::string support = period.support.value_or(
        sits_on_a_seat(posture) ? std::string(geometry::to_string(geometry::shipped_posture_support(posture))) : "ground");
    if ((support == "chair" || support == "bench") && !any_seated)
      return make_error(period.support_source.where() + ": support '" + support +
                        "' needs a seated posture (\"sitting\", \"sitting_reading\") in the period");
    if (sits_on_a_seat(posture)) {
      if (support == "ground")
        return make_error(period.support_source.where() + ": posture '" + posture +
                          "' sits on a seat: support chair, bench or none (on the ground: "
                          "posture \"sitting_on_ground\")");
      if (support == "chair" || support == "bench") {
        Occluder seat;
        seat.kind = support == "chair" ? Occluder::Kind::chair : Occluder::Kind::bench;
        out.push_back(seat);
      }
    }
    return out;
  };
}

// Edges shared by two zones, counted (symmetric), from the mesh the doses are laid out on.
std::vector<std::vector<int>> zone_borders(const geometry::Mesh& mesh) {
  const std::size_t z = mesh.zone_names.size();
  std::vector<std::vector<int>> border(z, std::vector<int>(z, 0));
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const auto a = mesh.vertex_zone[t[k]], b = mesh.vertex_zone[t[(k + 1) % 3]];
      if (a != b) ++border[a][b], ++border[b][a];
    }
  return border;
}

// The other side's zone of a "_left"/"_right" zone, if the body has it.
std::optional<std::size_t> mirror_zone(const std::vector<std::string>& names, const std::string& zone) {
  std::string twin;
  if (zone.ends_with("_left")) twin = zone.substr(0, zone.size() - 5) + "_right";
  else if (zone.ends_with("_right")) twin = zone.substr(0, zone.size() - 6) + "_left";
  else return std::nullopt;
  auto it = std::find(names.begin(), names.end(), twin);
  if (it == names.end()) return std::nullopt;
  return static_cast<std::size_t>(it - names.begin());
}

// "zone X is left bare between covered zones A and B": an uncovered zone most of whose outline
// (kEnclosedShare, not counting its own bare other side) borders covered zones, on two sides that
// do not touch each other (the bare buttocks between a shirt's lower back and trousers' thighs, a
// knee between the thighs and shins of a garment). That is more often a forgotten zone than a
// choice; swimwear's bare shoulders or thighs border covered skin on a third of their outline.
std::vector<std::string> coverage_gaps(const std::vector<std::vector<int>>& border, const std::vector<char>& covered,
                                       const std::vector<std::string>& names) {
  constexpr double kEnclosedShare = 0.6;
  std::vector<std::string> out;
  for (std::size_t z = 0; z < names.size(); ++z) {
    if (covered[z]) continue;
    const auto twin = mirror_zone(names, names[z]);
    int total = 0, enclosed = 0;
    std::vector<std::size_t> around;
    for (std::size_t n = 0; n < names.size(); ++n) {
      if (!border[z][n] || (twin && n == *twin && !covered[n])) continue;
      total += border[z][n];
      if (covered[n]) enclosed += border[z][n], around.push_back(n);
    }
    if (total == 0 || enclosed < kEnclosedShare * total) continue;
    for (std::size_t i = 0; i < around.size(); ++i)
      for (std::size_t j = i + 1; j < around.size(); ++j)
        if (!border[around[i]][around[j]]) {
          out.push_back("zone '" + names[z] + "' is left bare between covered zones '" + names[around[i]] + "' and '" +
                        names[around[j]] + "'");
          i = j = around.size();
        }
  }
  return out;
}

}  // namespace

Result<ProfileExposure> ProfileExposure::create(profile::Profile profile, BodyProvider provider,
                                                ExposureOptions options) {
  ProfileExposure pe;
  pe.options_.bearing_seed = options.bearing_seed;  // direct_table_for reads it below
  BodyProvider bodies = caching_provider(std::move(provider));
  for (const auto& period : profile.periods) {
    PreparedPeriod prepared;
    auto occluders_for = posture_occluders(period);
    for (const auto& share : period.postures) {
      auto occluders = occluders_for(share.posture);
      if (!occluders) return occluders.error();
      auto body = bodies(share.posture, *occluders);
      if (!body) return make_error(period.postures_source.where() + ": posture '" + share.posture + "': " + body.message());
      if (!*body) return make_error(period.postures_source.where() + ": posture '" + share.posture + "': no body built");
      const geometry::Mesh& mesh = (*body)->mesh();
      if (!pe.reference_body_) {
        auto layout = dose::DoseAccumulator::create(mesh);
        if (!layout) return make_error(period.postures_source.where() + ": posture '" + share.posture + "': " + layout.message());
        pe.layout_ = layout->layout();
        pe.reference_body_ = *body;
        pe.reference_posture_ = share.posture;
      } else if (mesh.vertex_count() != pe.layout_.vertex_area_m2.size() || mesh.vertex_zone != pe.layout_.vertex_zone ||
                 mesh.zone_names != pe.layout_.zone_names) {
        std::ostringstream s;
        s << period.postures_source.where() << ": posture '" << share.posture << "' has " << mesh.vertex_count()
          << " vertices in " << mesh.zone_names.size() << " zones but the profile's first posture has "
          << pe.layout_.vertex_area_m2.size() << " in " << pe.layout_.zone_names.size()
          << ": every posture of a profile must share one topology";
        return make_error(s.str());
      }
      prepared.bodies.emplace_back(*body, share.weight);
    }
    prepared.world_fixed_occluders = std::any_of(period.occluders.begin(), period.occluders.end(),
                                                   [](const Occluder& o) { return visibility::is_world_fixed(o); });
    pe.periods_.push_back(std::move(prepared));
  }
  if (!pe.reference_body_) return make_error(profile.file + ": the profile has no postures");

  // Protections, resolved against the zones of the body.
  const std::size_t n = pe.layout_.vertex_area_m2.size();
  const auto& zone_names = pe.layout_.zone_names;
  const auto borders = zone_borders(pe.reference_body_->mesh());
  for (std::size_t i = 0; i < profile.periods.size(); ++i) {
    const profile::Period& period = profile.periods[i];
    PreparedPeriod& prepared = pe.periods_[i];
    std::vector<double> zone_transmission(zone_names.size(), 1.0);
    std::vector<int> covered_by(zone_names.size(), -1);
    for (std::size_t g = 0; g < period.clothing.size(); ++g) {
      const profile::Clothing& garment = period.clothing[g];
      auto zones = resolve_zones(garment.zones, zone_names, garment.source);
      if (!zones) return zones.error();
      // Layers multiply: each garment covers its share of the zone independently of the others
      // (boots over trouser legs: 1/50 x (1 - 0.4)), the rule of independent random coverage.
      for (std::uint16_t z : *zones) {
        covered_by[z] = static_cast<int>(g);
        zone_transmission[z] *= profile::clothing_transmission(garment);
      }
    }
    std::vector<char> covered(zone_names.size(), 0);
    // Mostly covered (a short sleeve's half of the upper arm counts; a hat's 30 % of the head's back not).
    for (std::size_t z = 0; z < zone_names.size(); ++z) covered[z] = covered_by[z] >= 0 && zone_transmission[z] <= 0.6;
    for (const auto& gap : coverage_gaps(borders, covered, zone_names)) {
      const std::string w = profile.file + ": period '" + period.name + "': " + gap;
      spdlog::warn("{}", w);
      pe.warnings_.push_back(w);
    }
    std::vector<std::uint8_t> zone_sunscreen(zone_names.size(), 0);
    if (period.sunscreen) {
      auto zones = resolve_zones(period.sunscreen->zones, zone_names, period.sunscreen->source);
      if (!zones) return zones.error();
      for (std::uint16_t z : *zones) zone_sunscreen[z] = 1;
    }
    prepared.clothing_transmission.resize(n);
    prepared.sunscreen_vertex.resize(n);
    prepared.work_mask.resize(n);
    for (std::size_t v = 0; v < n; ++v) {
      const std::uint16_t z = pe.layout_.vertex_zone[v];
      prepared.clothing_transmission[v] = zone_transmission[z];
      prepared.sunscreen_vertex[v] = zone_sunscreen[z];
      prepared.work_mask[v] = zone_transmission[z] > 0 ? 1 : 0;
      prepared.any_fully_covered = prepared.any_fully_covered || zone_transmission[z] == 0;
    }
  }

  // Zones read: their per-minute increments are aggregated, and only theirs.
  if (options.zones_read.empty()) {
    for (std::size_t z = 0; z < zone_names.size(); ++z) pe.zones_read_.push_back(static_cast<std::uint16_t>(z));
  } else {
    for (const auto& name : options.zones_read) {
      auto it = std::find(zone_names.begin(), zone_names.end(), name);
      if (it == zone_names.end())
        return make_error("zones read: no zone named '" + name + "' on the body (zones: " + zone_list(zone_names) + ")");
      pe.zones_read_.push_back(static_cast<std::uint16_t>(it - zone_names.begin()));
    }
  }
  // Direct-beam tables for the periods whose direct factor depends on the sun's zenith alone.
  if (options.direct_table_step_deg > 0) {
    for (std::size_t i = 0; i < profile.periods.size(); ++i) {
      PreparedPeriod& prepared = pe.periods_[i];
      if (prepared.world_fixed_occluders || profile.periods[i].orientation.mode == profile::OrientationMode::fixed) continue;
      const std::vector<std::uint8_t> mask =
          options.shortcuts && prepared.any_fully_covered ? prepared.work_mask : std::vector<std::uint8_t>{};
      for (const auto& [body, weight] : prepared.bodies)
        prepared.direct_tables.push_back(pe.direct_table_for(body, profile.periods[i].orientation, mask, options.direct_table_step_deg));
    }
  }
  pe.zone_vertices_.assign(zone_names.size(), {});
  pe.zone_area_m2_.assign(zone_names.size(), 0.0);
  for (std::size_t v = 0; v < n; ++v) {
    pe.zone_vertices_[pe.layout_.vertex_zone[v]].push_back(static_cast<std::uint32_t>(v));
    pe.zone_area_m2_[pe.layout_.vertex_zone[v]] += pe.layout_.vertex_area_m2[v];
  }
  pe.evaluated_.resize(n);
  pe.combined_.resize(n);
  pe.profile_ = std::move(profile);
  pe.options_ = std::move(options);
  return pe;
}

std::shared_ptr<DirectTable> ProfileExposure::direct_table_for(const std::shared_ptr<const PosedBody>& body,
                                                               const profile::Orientation& orientation,
                                                               const std::vector<std::uint8_t>& mask, double step_deg) {
  using profile::OrientationMode;
  std::vector<double> azimuths_deg{0.0};
  double jitter_deg = 0;
  if (orientation.mode == OrientationMode::back_to_sun) azimuths_deg = {180.0};
  if (orientation.mode == OrientationMode::random) {
    const int k = orientation.bearings;
    azimuths_deg.clear();
    for (int i = 0; i < k; ++i) azimuths_deg.push_back(i * (360.0 / k));
    jitter_deg = 360.0 / k;
  }
  std::ostringstream key;
  key << static_cast<const void*>(body.get()) << "|" << static_cast<int>(orientation.mode) << "|" << azimuths_deg.size() << "|"
      << std::string(mask.begin(), mask.end());
  auto& table = direct_tables_[key.str()];
  if (!table)
    table = std::make_shared<DirectTable>(body, std::move(azimuths_deg), jitter_deg, step_deg, mask,
                                          bearing_rotation(options_.bearing_seed));
  return table;
}

std::size_t ProfileExposure::direct_table_bytes() const {
  std::size_t bytes = 0;
  for (const auto& [key, table] : direct_tables_) bytes += table->bytes();
  return bytes;
}

std::vector<std::shared_ptr<DirectTable>> ProfileExposure::direct_tables_at(std::chrono::sys_seconds minute_start_utc) const {
  const auto period = profile_.active_period_index(minute_start_utc);
  if (!period) return {};
  return periods_[*period].direct_tables;
}

std::shared_ptr<const PosedBody> ProfileExposure::main_body_of_period(std::size_t period) const {
  const auto& bodies = periods_.at(period).bodies;
  if (bodies.empty()) return reference_body_;
  return std::max_element(bodies.begin(), bodies.end(), [](const auto& a, const auto& b) { return a.second < b.second; })
      ->first;
}

dose::DoseAccumulator ProfileExposure::new_accumulator() const {
  // The layout was validated when the reference body was accepted in create().
  return dose::DoseAccumulator::create(layout_).value();
}

Status ProfileExposure::check_state(const dose::DoseAccumulator& state) const {
  const auto& l = state.layout();
  if (l.vertex_zone != layout_.vertex_zone || l.zone_names != layout_.zone_names || l.vertex_area_m2 != layout_.vertex_area_m2) {
    std::ostringstream s;
    s << "dose state of " << l.vertex_area_m2.size() << " vertices in " << l.zone_names.size()
      << " zones does not fit profile '" << profile_.name << "' (" << layout_.vertex_area_m2.size() << " vertices in "
      << layout_.zone_names.size() << " zones): the body or its resolution changed";
    return make_error(s.str());
  }
  return Ok{};
}

MinuteOutcome ProfileExposure::add_minute(const MinuteInput& minute, dose::DoseAccumulator& accumulator) {
  dose::DoseAccumulator* one[] = {&accumulator};
  return add_minute(minute, one);
}

// The direct beam of each posture from its table, and E_d F_sky + E_r F_gnd once per posture (at
// any bearing: with nothing world-fixed they do not change when the body turns).
void ProfileExposure::combine_with_tables(const SunGeometry& sun, const sky::Components& components,
                                          const sky::DiffuseSky& sky_no_aureole, const PreparedPeriod& prepared,
                                          const std::vector<std::uint8_t>* mask, MinuteOutcome& outcome) {
  const std::size_t n = combined_.direct_wm2.size();
  sky::Components sky_only = components;
  sky_only.direct_normal_wm2 = 0;
  const bool sky_light = !options_.shortcuts || sky_only.diffuse_wm2 != 0 || sky_only.reflected_wm2 != 0;
  for (std::size_t j = 0; j < prepared.bodies.size(); ++j) {
    const auto& [body, posture_weight] = prepared.bodies[j];
    outcome.irradiance_calls +=
        prepared.direct_tables[j]->add(sun.zenith_deg, posture_weight * components.direct_normal_wm2, combined_.direct_wm2);
    ++outcome.table_lookups;
    if (!sky_light) continue;
    body->irradiance(sun, 0.0, sky_only, sky_no_aureole, mask, evaluated_);
    ++outcome.irradiance_calls;
    for (std::size_t v = 0; v < n; ++v) {
      combined_.diffuse_wm2[v] += posture_weight * evaluated_.diffuse_wm2[v];
      combined_.reflected_wm2[v] += posture_weight * evaluated_.reflected_wm2[v];
    }
  }
}

// Every posture at every bearing of the orientation mode, through PosedBody::irradiance.
void ProfileExposure::combine_bearings(const MinuteInput& minute, const sky::Components& components,
                                       const sky::DiffuseSky& sky_no_aureole, const profile::Period& period,
                                       const PreparedPeriod& prepared, const std::vector<std::uint8_t>* mask,
                                       MinuteOutcome& outcome) {
  const std::size_t n = combined_.direct_wm2.size();
  auto bearings_used = bearings(period.orientation, minute.sun, minute.minute_start_utc, bearing_rotation(options_.bearing_seed));
  if (options_.shortcuts && components.direct_normal_wm2 == 0 && !prepared.world_fixed_occluders &&
      bearings_used.size() > 1) {
    // Flat ground and a sky whose only bearing-dependent term, the aureole, exists only with a beam
    // (sky::diffuse_sky): diffuse and reflected irradiance do not change when the body turns about
    // the vertical, so one bearing stands for all K.
    bearings_used = {{bearings_used.front().first, 1.0}};
  }
  // The sky without its aureole and flat ground: E_d F_sky (plus the gradient's M) and E_r F_gnd
  // are the same at every bearing, so only the first bearing of a posture evaluates them (with the
  // whole posture weight: the bearing weights sum to 1) and the other bearings cast direct rays only.
  const bool sky_once_per_posture = options_.shortcuts && !prepared.world_fixed_occluders && bearings_used.size() > 1;
  sky::Components direct_only = components;
  direct_only.diffuse_wm2 = 0;
  direct_only.reflected_wm2 = 0;
  for (const auto& [body, posture_weight] : prepared.bodies) {
    for (std::size_t b = 0; b < bearings_used.size(); ++b) {
      const auto [bearing_deg, bearing_weight] = bearings_used[b];
      const bool with_sky = !sky_once_per_posture || b == 0;
      body->irradiance(minute.sun, bearing_deg, with_sky ? components : direct_only,
                       with_sky ? sky_no_aureole : sky::DiffuseSky{}, mask, evaluated_);
      ++outcome.irradiance_calls;
      const double w = posture_weight * bearing_weight;
      if (!with_sky) {
        for (std::size_t v = 0; v < n; ++v) combined_.direct_wm2[v] += w * evaluated_.direct_wm2[v];
        continue;
      }
      const double w_sky = sky_once_per_posture ? posture_weight : w;
      for (std::size_t v = 0; v < n; ++v) {
        combined_.direct_wm2[v] += w * evaluated_.direct_wm2[v];
        combined_.diffuse_wm2[v] += w_sky * evaluated_.diffuse_wm2[v];
        combined_.reflected_wm2[v] += w_sky * evaluated_.reflected_wm2[v];
      }
    }
  }
}

MinuteOutcome ProfileExposure::add_minute(const MinuteInput& minute, std::span<dose::DoseAccumulator* const> accumulators) {
  MinuteOutcome outcome;
  outcome.period = profile_.active_period_index(minute.minute_start_utc);
  if (!outcome.period || (minute.components.flags & sky::kFlagMissing)) return outcome;
  const profile::Period& period = profile_.periods[*outcome.period];
  const PreparedPeriod& prepared = periods_[*outcome.period];
  const std::size_t n = layout_.vertex_area_m2.size();
  for (const auto* acc : accumulators) {
    if (acc->vertex_count() != n) throw std::invalid_argument("ProfileExposure::add_minute: accumulator of another body");
  }
  outcome.dosed = true;

  sky::Components components = minute.components;
  if (period.albedo) {
    // The person's own ground (snow, sand) replaces whatever the station's ground reflects.
    components.reflected_wm2 = *period.albedo * components.global_wm2;
    components.flags |= sky::kFlagReflectedFromAlbedo;
  }
  if (period.sunscreen)
    outcome.sunscreen_transmission = profile::sunscreen_transmission(*period.sunscreen, *profile_.zone, minute.minute_start_utc);

  const bool no_light = components.direct_normal_wm2 == 0 && components.diffuse_wm2 == 0 && components.reflected_wm2 == 0;
  if (options_.shortcuts && no_light) {
    for (auto* acc : accumulators) acc->add_zero_irradiance(kMinuteS);
    if (options_.report_increments)
      for (std::uint16_t z : zones_read_) outcome.zone_increments.push_back({z, {}});
    return outcome;
  }

  const std::vector<std::uint8_t>* mask =
      options_.shortcuts && prepared.any_fully_covered ? &prepared.work_mask : nullptr;
  std::fill(combined_.direct_wm2.begin(), combined_.direct_wm2.end(), 0.0);
  std::fill(combined_.diffuse_wm2.begin(), combined_.diffuse_wm2.end(), 0.0);
  std::fill(combined_.reflected_wm2.begin(), combined_.reflected_wm2.end(), 0.0);
  const sky::DiffuseSky diffuse = sky::diffuse_sky(options_.sky_model, components, minute.sun.zenith_deg);
  sky::DiffuseSky sky_no_aureole = diffuse;
  sky_no_aureole.circumsolar_normal_wm2 = 0;
  if (!prepared.direct_tables.empty() && components.direct_normal_wm2 > 0 && minute.sun.zenith_deg < 90)
    combine_with_tables(minute.sun, components, sky_no_aureole, prepared, mask, outcome);
  else
    combine_bearings(minute, components, sky_no_aureole, period, prepared, mask, outcome);
  // The aureole: a point source at the sun, so its factor is the beam's max(0, n.s) V(s), averaged
  // over the same postures and bearings. diffuse_sky gives it only with E_b > 0, so the combined
  // direct irradiance divided by E_b is that factor, exactly (tables and ray casts alike).
  if (diffuse.circumsolar_normal_wm2 > 0 && components.direct_normal_wm2 > 0) {
    const double per_beam = diffuse.circumsolar_normal_wm2 / components.direct_normal_wm2;
    for (std::size_t v = 0; v < n; ++v) combined_.diffuse_wm2[v] += per_beam * combined_.direct_wm2[v];
  }

  // Protections: clothing per zone (1/UPF over the covered fraction), sunscreen where applied.
  const double ss = outcome.sunscreen_transmission;
  for (std::size_t v = 0; v < n; ++v) {
    const double t = prepared.clothing_transmission[v] * (prepared.sunscreen_vertex[v] ? ss : 1.0);
    combined_.direct_wm2[v] *= t;
    combined_.diffuse_wm2[v] *= t;
    combined_.reflected_wm2[v] *= t;
  }
  for (auto* acc : accumulators) acc->add(combined_, kMinuteS, mask);
  if (!options_.report_increments) return outcome;

  outcome.zone_increments.reserve(zones_read_.size());
  for (std::uint16_t z : zones_read_) {
    ZoneIncrement inc{z, {}};
    const double area = zone_area_m2_[z];
    if (area > 0) {
      double d = 0, f = 0, r = 0;
      for (std::uint32_t v : zone_vertices_[z]) {
        const double a = layout_.vertex_area_m2[v];
        d += a * combined_.direct_wm2[v];
        f += a * combined_.diffuse_wm2[v];
        r += a * combined_.reflected_wm2[v];
      }
      inc.mean_jm2 = {d / area * kMinuteS, f / area * kMinuteS, r / area * kMinuteS};
    }
    outcome.zone_increments.push_back(inc);
  }
  return outcome;
}

}  // namespace uvdose::exposure
