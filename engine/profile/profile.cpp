// TOML parsing and validation of activity profiles (through the common strict TomlReader), the
// DST-aware schedule lookup, and the transmission of clothing and sunscreen (docs/profiles.md).
#include "engine/profile/profile.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "common/toml_reader.hpp"
#include "engine/profile/garments.hpp"

namespace uvdose::profile {

std::string SourceRef::where() const {
  std::ostringstream s;
  s << file << ":" << line << ": " << key;
  return s.str();
}

std::string_view to_string(OrientationMode mode) {
  switch (mode) {
    case OrientationMode::fixed: return "fixed";
    case OrientationMode::facing_sun: return "facing_sun";
    case OrientationMode::back_to_sun: return "back_to_sun";
    case OrientationMode::random: return "random";
  }
  return "random";
}

double largest_albedo(const Profile& profile, double station_albedo) {
  double largest = station_albedo;
  for (const Period& p : profile.periods) largest = std::max(largest, p.albedo.value_or(station_albedo));
  return largest;
}

bool zone_matches(std::string_view pattern, std::string_view zone) {
  if (!pattern.empty() && pattern.back() == '*') return zone.starts_with(pattern.substr(0, pattern.size() - 1));
  return pattern == zone;
}

double clothing_transmission(const Clothing& clothing) {
  const double through = clothing.upf ? 1.0 / *clothing.upf : 0.0;
  return (1.0 - clothing.coverage) + clothing.coverage * through;
}

double sunscreen_transmission(const Sunscreen& sunscreen, const TimeZone& zone,
                              std::chrono::sys_seconds utc) {
  using namespace std::chrono;
  const auto local = zone.to_local(utc);
  const auto day = floor<days>(local);
  std::optional<sys_seconds> latest;
  auto consider = [&](minutes local_time_of_day) {
    // The UTC instant this local time denotes today (the earlier one in a repeated hour,
    // the end of the gap in a skipped hour).
    const sys_seconds at = zone.to_sys(day + local_time_of_day, Choose::earliest);
    if (at <= utc && (!latest || at > *latest)) latest = at;
  };
  for (minutes a : sunscreen.applied_at) consider(a);
  if (sunscreen.reapply_every && !sunscreen.applied_at.empty()) {
    for (minutes a = sunscreen.applied_at.front() + *sunscreen.reapply_every; a < hours(24);
         a += *sunscreen.reapply_every)
      consider(a);
  }
  if (!latest || utc - *latest >= sunscreen.lasts) return 1.0;
  const double effective_spf = std::max(1.0, sunscreen.spf * sunscreen.efficacy);
  return 1.0 / effective_spf;
}

namespace {

using std::chrono::minutes;

SourceRef ref(const TomlValue& v) { return SourceRef{v.file(), v.line(), v.key()}; }
SourceRef ref(const TomlReader& r) { return SourceRef{r.file(), r.line(), r.path()}; }

// A non-empty array of non-empty names (zones, days).
std::vector<std::string> get_names(const TomlValue& v) {
  std::vector<std::string> out = v.strings();
  const std::vector<TomlValue> elements = v.array();
  for (std::size_t i = 0; i < out.size(); ++i)
    if (out[i].empty()) elements[i].fail("empty name");
  return out;
}

// A local time of day: a TOML local time (07:30:00) or a string "07:30"; "24:00" when allowed.
minutes get_time_of_day(const TomlValue& v, bool allow_24) {
  const toml::node& n = v.node();
  int h = -1, m = -1;
  if (const auto* t = n.as_time()) {
    const toml::time tv = t->get();
    if (tv.second != 0 || tv.nanosecond != 0) v.fail("seconds are not supported, use HH:MM");
    h = tv.hour;
    m = tv.minute;
  } else if (n.is_string()) {
    const std::string s = *n.value<std::string>();
    if (s.size() != 5 || s[2] != ':' || !std::isdigit(static_cast<unsigned char>(s[0])) ||
        !std::isdigit(static_cast<unsigned char>(s[1])) || !std::isdigit(static_cast<unsigned char>(s[3])) ||
        !std::isdigit(static_cast<unsigned char>(s[4])))
      v.fail("'" + s + "' is not a time of day HH:MM");
    h = (s[0] - '0') * 10 + (s[1] - '0');
    m = (s[3] - '0') * 10 + (s[4] - '0');
  } else {
    v.fail("expected a time of day (\"HH:MM\" or a TOML local time)");
  }
  const bool is_24 = h == 24 && m == 0;
  if (m > 59 || h > 24 || (h == 24 && !is_24) || (is_24 && !allow_24))
    v.fail("time of day out of range (00:00 to " + std::string(allow_24 ? "24:00" : "23:59") + ")");
  return minutes(h * 60 + m);
}

int get_skin_type(const TomlValue& v) {
  static const std::map<std::string, int> roman = {{"I", 1}, {"II", 2}, {"III", 3}, {"IV", 4}, {"V", 5}, {"VI", 6}};
  const toml::node& n = v.node();
  if (n.is_integer()) {
    const auto s = *n.value<std::int64_t>();
    if (s >= 1 && s <= 6) return static_cast<int>(s);
  } else if (n.is_string()) {
    auto it = roman.find(*n.value<std::string>());
    if (it != roman.end()) return it->second;
  }
  v.fail("expected a Fitzpatrick skin type 1..6 or \"I\"..\"VI\"");
}

// `posture = "..."` or `postures = [ { posture, weight }, ... ]`; nothing when neither is given.
std::optional<std::vector<PostureShare>> get_postures(TomlReader& t, SourceRef& source) {
  const auto single = t.get("posture");
  const auto mix = t.get("postures");
  if (!single && !mix) return std::nullopt;
  if (single && mix) mix->fail("give either 'posture' or 'postures', not both");
  if (single) {
    source = ref(*single);
    const std::string name = single->string();
    if (name.empty()) single->fail("empty posture name");
    return std::vector<PostureShare>{{name, 1.0}};
  }
  source = ref(*mix);
  const toml::array* a = mix->node().as_array();
  if (!a || a->empty()) mix->fail("expected a non-empty array of { posture = \"...\", weight = w }");
  std::vector<PostureShare> out;
  double total = 0;
  for (const TomlValue& e : mix->array()) {
    if (!e.node().is_table()) e.fail("expected { posture = \"...\", weight = w }");
    TomlReader er = e.table();
    er.only({"posture", "weight"});
    const TomlValue p = er.required("posture");
    const TomlValue w = er.required("weight");
    const std::string name = p.string();
    if (name.empty()) p.fail("empty posture name");
    const double weight = w.number(0, 1e9);
    if (weight <= 0) w.fail("a weight must be positive");
    for (const auto& prev : out)
      if (prev.posture == name) p.fail("posture '" + name + "' listed twice");
    out.push_back({name, weight});
    total += weight;
  }
  for (auto& s : out) s.weight /= total;
  return out;
}

Orientation get_orientation(const TomlValue& v) {
  static const std::map<std::string, OrientationMode> modes = {{"fixed", OrientationMode::fixed},
                                                               {"facing_sun", OrientationMode::facing_sun},
                                                               {"back_to_sun", OrientationMode::back_to_sun},
                                                               {"random", OrientationMode::random}};
  if (!v.node().is_table()) v.fail("expected a table { mode = \"fixed|facing_sun|back_to_sun|random\", ... }");
  TomlReader t = v.table();
  t.only({"mode", "bearing_deg", "bearings"});
  const TomlValue m = t.required("mode");
  const std::string mode_name = m.string();
  auto it = modes.find(mode_name);
  if (it == modes.end()) m.fail("unknown mode '" + mode_name + "' (fixed, facing_sun, back_to_sun, random)");
  Orientation o;
  o.mode = it->second;
  const auto b = t.get("bearing_deg");
  const auto k = t.get("bearings");
  if (o.mode == OrientationMode::fixed) {
    if (!b) t.missing("bearing_deg", "mode 'fixed' needs it");
    o.bearing_deg = std::fmod(b->number(-360, 360) + 360.0, 360.0);
  } else if (b) {
    b->fail("only mode 'fixed' takes a bearing");
  }
  if (k) {
    if (o.mode != OrientationMode::random) k->fail("only mode 'random' takes 'bearings'");
    o.bearings = static_cast<int>(k->integer(1, 360));
  }
  return o;
}

// `upf = U` or `opaque = true` of a garment table, into c.upf (opaque: empty). Neither: keep `fallback`.
void read_upf(TomlReader& t, Clothing& c, bool required) {
  const auto u = t.get("upf");
  const auto o = t.get("opaque");
  if (u && o) o->fail("give either 'upf' or 'opaque = true', not both");
  if (!u && !o) {
    if (required) t.missing("upf", "or 'opaque = true'");
    return;
  }
  if (u) {
    c.upf = u->number(1, 1e6);
  } else if (!o->node().is_boolean() || !*o->node().value<bool>()) {
    o->fail("expected 'opaque = true' (omit it for a garment with a UPF)");
  } else {
    c.upf.reset();
  }
}

// The parts of a catalogue garment as Clothing entries (one per part), with the catalogue's UPF.
std::vector<Clothing> from_catalogue(const TomlValue& where, const std::string& name) {
  const Garment* g = find_garment(name);
  if (!g) where.fail("unknown garment '" + name + "' (the catalogue: " + garment_names() +
                     "; or give a table with your own zones)");
  std::vector<Clothing> out;
  for (const auto& part : g->parts) {
    Clothing c;
    c.zones = part.zones;
    c.coverage = part.coverage;
    c.upf = g->upf;
    c.garment = g->name;
    c.brim = g->brim;
    c.source = ref(where);
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<Clothing> get_clothing(const TomlValue& v) {
  if (!v.node().is_array()) v.fail("expected an array of garment names or of { zones = [...], upf = U, coverage = c }");
  std::vector<Clothing> out;
  for (const TomlValue& e : v.array()) {
    if (e.node().is_string()) {
      for (auto& c : from_catalogue(e, e.string())) out.push_back(std::move(c));
      continue;
    }
    if (!e.node().is_table()) e.fail("expected a garment name or a table { zones = [...], upf = U }");
    TomlReader t = e.table();
    t.only({"garment", "zones", "upf", "opaque", "coverage"});
    const auto label = t.optional_string("garment");
    if (!t.has("zones")) {
      // A catalogue garment, perhaps with its own UPF: { garment = "trousers", upf = 20 }.
      if (!label) t.missing("zones", "or 'garment' naming one of the catalogue: " + garment_names());
      if (t.has("coverage")) t.fail("coverage", "a catalogue garment's coverage is its own; give 'zones' to set one");
      auto parts = from_catalogue(*t.get("garment"), *label);
      Clothing upf = parts.front();
      read_upf(t, upf, false);
      for (auto& c : parts) {
        c.upf = upf.upf;
        out.push_back(std::move(c));
      }
      continue;
    }
    Clothing c;
    c.source = ref(e);
    const TomlValue z = t.required("zones");
    c.zones = get_names(z);
    if (c.zones.empty()) z.fail("no zones listed");
    if (label) c.garment = *label;  // a label for people reading the file
    read_upf(t, c, true);
    if (auto cv = t.optional_number("coverage", 0, 1)) c.coverage = *cv;
    out.push_back(std::move(c));
  }
  return out;
}

std::optional<Sunscreen> get_sunscreen(const TomlValue& v) {
  if (v.node().is_boolean()) {
    if (*v.node().value<bool>()) v.fail("'sunscreen = true' says nothing: give a table { zones, spf, ... }");
    return std::nullopt;  // `sunscreen = false` cancels the defaults
  }
  if (!v.node().is_table()) v.fail("expected a table { zones = [...], spf = S, applied_at = [...] } or false");
  TomlReader t = v.table();
  t.only({"zones", "spf", "efficacy", "applied_at", "reapply_every_min", "lasts_min"});
  Sunscreen s;
  s.source = ref(v);
  const TomlValue z = t.required("zones");
  s.zones = get_names(z);
  if (s.zones.empty()) z.fail("no zones listed");
  s.spf = t.required_number("spf", 1, 100);
  if (const auto e = t.get("efficacy")) {
    s.efficacy = e->number(0, 1);
    if (s.efficacy <= 0) e->fail("efficacy must be in (0, 1]");
  }
  const TomlValue at = t.required("applied_at", "local times of application");
  const toml::array* times = at.node().as_array();
  if (!times || times->empty()) at.fail("expected a non-empty array of \"HH:MM\"");
  for (const TomlValue& e : at.array()) {
    const minutes m = get_time_of_day(e, false);
    if (!s.applied_at.empty() && m <= s.applied_at.back()) e.fail("times must ascend");
    s.applied_at.push_back(m);
  }
  if (auto r = t.optional_integer("reapply_every_min", 10, 1440)) s.reapply_every = minutes(*r);
  if (auto l = t.optional_integer("lasts_min", 1, 1440)) s.lasts = minutes(*l);
  return s;
}

std::vector<visibility::Occluder> get_occluders(const TomlValue& v, const std::filesystem::path& base_dir) {
  using Kind = visibility::Occluder::Kind;
  // The keys each kind reads; any other key is an error rather than silently ignored.
  static const std::map<Kind, std::set<std::string>> keys = {
      {Kind::cap, {"kind", "brim_width_m"}},
      {Kind::wide_brim_hat, {"kind", "brim_width_m"}},
      {Kind::parasol, {"kind", "radius_m", "height_m", "distance_m", "bearing_deg"}},
      {Kind::wall, {"kind", "height_m", "distance_m", "bearing_deg", "width_m"}},
      {Kind::mesh_file, {"kind", "mesh_path"}}};
  if (!v.node().is_array()) v.fail("expected an array of { kind = \"cap|wide_brim_hat|parasol|wall|mesh_file\", ... }");
  std::vector<visibility::Occluder> out;
  for (const TomlValue& e : v.array()) {
    if (!e.node().is_table()) e.fail("expected a table { kind = ..., ... }");
    TomlReader t = e.table();
    const TomlValue kn = t.required("kind");
    const std::string kind_name = kn.string();
    const auto kind = visibility::parse_occluder_kind(kind_name);
    if (!kind) kn.fail("unknown occluder '" + kind_name + "' (cap, wide_brim_hat, parasol, wall, mesh_file)");
    visibility::Occluder o;
    o.kind = *kind;
    t.only(keys.at(o.kind));
    for (auto [name, lo, hi, target] :
         {std::tuple{"brim_width_m", 0.0, 1.0, &o.brim_width_m}, std::tuple{"radius_m", 0.05, 10.0, &o.radius_m},
          std::tuple{"height_m", 0.1, 50.0, &o.height_m}, std::tuple{"distance_m", 0.0, 100.0, &o.distance_m},
          std::tuple{"bearing_deg", -360.0, 360.0, &o.bearing_deg}, std::tuple{"width_m", 0.1, 1000.0, &o.width_m}}) {
      if (auto num = t.optional_number(name, lo, hi)) *target = *num;
    }
    if (o.kind == Kind::mesh_file) {
      if (!t.has("mesh_path")) t.missing("mesh_path", "kind 'mesh_file' needs it");
      const std::filesystem::path mp(t.required_string("mesh_path"));
      o.mesh_path = (mp.is_absolute() ? mp : base_dir / mp).lexically_normal().string();
    }
    out.push_back(std::move(o));
  }
  return out;
}

std::array<bool, 7> get_days(const TomlValue& v) {
  static const std::map<std::string, unsigned> names = {{"sun", kSunday},    {"mon", kMonday}, {"tue", kTuesday},
                                                        {"wed", kWednesday}, {"thu", kThursday}, {"fri", kFriday},
                                                        {"sat", kSaturday}};
  std::array<bool, 7> out{};
  if (v.node().is_string()) {
    const std::string s = *v.node().value<std::string>();
    if (s == "daily") out.fill(true);
    else if (s == "weekdays") out = {false, true, true, true, true, true, false};
    else if (s == "weekends") out = {true, false, false, false, false, false, true};
    else v.fail("expected \"daily\", \"weekdays\", \"weekends\" or an array like [\"mon\", \"tue\"]");
    return out;
  }
  const std::vector<std::string> list = get_names(v);
  if (list.empty()) v.fail("no days listed");
  for (const auto& d : list) {
    auto it = names.find(d);
    if (it == names.end()) v.fail("unknown day '" + d + "' (mon, tue, wed, thu, fri, sat, sun)");
    out[it->second] = true;
  }
  return out;
}

std::array<bool, 12> get_months(const TomlValue& v) {
  const toml::array* a = v.node().as_array();
  if (!a || a->empty()) v.fail("expected a non-empty array of months 1..12");
  std::array<bool, 12> out{};
  for (const TomlValue& m : v.array()) out[static_cast<std::size_t>(m.integer(1, 12) - 1)] = true;
  return out;
}

// Keys a period may take, and the subset that [defaults] may give every period.
const std::set<std::string> kInheritable = {"posture", "postures", "orientation", "clothing", "sunscreen", "occluders", "albedo", "support"};
std::set<std::string> period_keys() {
  std::set<std::string> k = kInheritable;
  for (const char* own : {"name", "start", "end", "days", "months"}) k.insert(own);
  return k;
}

// Reads the inheritable keys of `t` into `p` (those present only).
void read_settings(TomlReader& t, const std::filesystem::path& base_dir, Period& p, bool& has_postures) {
  SourceRef posture_source;
  if (auto postures = get_postures(t, posture_source)) {
    p.postures = std::move(*postures);
    p.postures_source = posture_source;
    has_postures = true;
  }
  if (const auto v = t.get("orientation")) p.orientation = get_orientation(*v);
  if (const auto v = t.get("clothing")) p.clothing = get_clothing(*v);
  if (const auto v = t.get("sunscreen")) p.sunscreen = get_sunscreen(*v);
  if (const auto v = t.get("occluders")) p.occluders = get_occluders(*v, base_dir);
  if (auto albedo = t.optional_number("albedo", 0, 1)) p.albedo = *albedo;
  if (const auto v = t.get("support")) {
    p.support = v->choice({"chair", "bench", "ground", "none"});
    p.support_source = ref(*v);
  }
}

// A hat from the catalogue brings its brim, unless the period names a hat occluder itself.
void add_brims(Period& p) {
  const bool has_hat = std::any_of(p.occluders.begin(), p.occluders.end(), [](const visibility::Occluder& o) {
    return o.kind == visibility::Occluder::Kind::cap || o.kind == visibility::Occluder::Kind::wide_brim_hat;
  });
  if (has_hat) return;
  for (const Clothing& c : p.clothing)
    if (c.brim) {
      p.occluders.push_back(*c.brim);
      return;  // one hat on one head
    }
}

bool share_a_day(const Period& a, const Period& b) {
  bool day = false, month = false;
  for (std::size_t i = 0; i < 7; ++i) day = day || (a.weekdays[i] && b.weekdays[i]);
  for (std::size_t i = 0; i < 12; ++i) month = month || (a.months[i] && b.months[i]);
  return day && month;
}

// Throws ConfigError; parse_profile turns it into the Result.
Profile parse_table(const toml::table& root, const std::string& file, const ProfileClock& clock) {
  const std::filesystem::path base_dir = std::filesystem::path(file).parent_path();
  TomlReader r(root, file);
  r.only({"name", "description", "timezone", "skin_type", "defaults", "period"});
  Profile prof;
  prof.file = file;
  prof.name = r.required_string("name");
  if (auto d = r.optional_string("description")) prof.description = *d;
  const TomlValue tz = r.required("timezone", "an IANA zone such as \"Europe/Zurich\", or \"station\"");
  prof.timezone_written = tz.string();
  std::string tz_name = prof.timezone_written;
  if (!clock.override_zone.empty()) {
    tz_name = clock.override_zone;  // the run's zone for every profile; checked by its caller too
  } else if (tz_name == "station") {
    if (clock.station_zone.empty())
      tz.fail("\"station\": no station zone is known here (give a station with a [station] timezone, or a profile time zone)");
    tz_name = clock.station_zone;
  }
  const auto zone = TimeZone::locate(tz_name);
  if (!zone) {
    if (tz_name == prof.timezone_written) tz.fail("unknown time zone '" + tz_name + "'");
    tz.fail("unknown time zone '" + tz_name + "' (from " +
            (clock.override_zone.empty() ? (clock.station_from.empty() ? std::string("the station") : clock.station_from)
                                         : std::string("the profile time zone")) + ")");
  }
  prof.zone = *zone;
  prof.timezone = tz_name;
  prof.skin_type = get_skin_type(r.required("skin_type", "Fitzpatrick 1..6"));

  Period defaults;
  bool defaults_have_postures = false;
  if (auto d = r.optional_table("defaults")) {
    d->only(kInheritable);
    read_settings(*d, base_dir, defaults, defaults_have_postures);
  }

  r.required("period", "a profile needs at least one [[period]] outdoors");
  const std::set<std::string> known = period_keys();
  for (TomlReader& t : r.tables("period")) {
    t.only(known);
    Period p = defaults;
    p.source = ref(t);
    bool has_postures = defaults_have_postures;
    read_settings(t, base_dir, p, has_postures);
    if (!has_postures) t.missing("posture", "here or in [defaults]");
    p.name = t.string("name", t.path());
    add_brims(p);
    const TomlValue start = t.required("start");
    const TomlValue end = t.required("end");
    p.start = get_time_of_day(start, false);
    p.end = get_time_of_day(end, true);
    if (p.end <= p.start) end.fail("must be later than 'start' (split a period that crosses midnight)");
    if (const auto d = t.get("days")) p.weekdays = get_days(*d);
    if (const auto m = t.get("months")) p.months = get_months(*m);
    for (const Period& q : prof.periods) {
      if (share_a_day(p, q) && p.start < q.end && q.start < p.end) {
        std::ostringstream s;
        s << "overlaps " << q.source.key << " '" << q.name << "' (line " << q.source.line << ") on a common day";
        start.fail(s.str());
      }
    }
    prof.periods.push_back(std::move(p));
  }
  return prof;
}

}  // namespace

Result<Profile> parse_profile(std::string_view toml_text, const std::string& file, const ProfileClock& clock) {
  try {
    return parse_table(parse_toml_text(toml_text, file), file, clock);
  } catch (const ConfigError& e) {
    return make_error(e.what());
  }
}

Result<Profile> load_profile(const std::string& path, const ProfileClock& clock) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(path + ": cannot open the profile");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_profile(text.str(), path, clock);
}

std::optional<std::size_t> Profile::active_period_index(std::chrono::sys_seconds utc) const {
  using namespace std::chrono;
  const auto local = zone->to_local(utc);
  const auto day = floor<days>(local);
  const auto time_of_day = floor<minutes>(local - day);
  const unsigned weekday = date::weekday(day).c_encoding();
  const unsigned month = unsigned(date::year_month_day(day).month());
  for (std::size_t i = 0; i < periods.size(); ++i) {
    const Period& p = periods[i];
    if (p.weekdays[weekday] && p.months[month - 1] && time_of_day >= p.start && time_of_day < p.end) return i;
  }
  return std::nullopt;
}

const Period* Profile::active_period(std::chrono::sys_seconds utc) const {
  auto i = active_period_index(utc);
  return i ? &periods[*i] : nullptr;
}

date::local_days Profile::local_day(std::chrono::sys_seconds utc) const {
  return std::chrono::floor<date::days>(zone->to_local(utc));
}

}  // namespace uvdose::profile
