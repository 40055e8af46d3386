// TOML parsing and validation of activity profiles, the DST-aware schedule lookup, and the
// transmission of clothing and sunscreen (formulas in docs/profiles.md).
#include "engine/profile/profile.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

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

bool zone_matches(std::string_view pattern, std::string_view zone) {
  if (!pattern.empty() && pattern.back() == '*') return zone.starts_with(pattern.substr(0, pattern.size() - 1));
  return pattern == zone;
}

double clothing_transmission(const Clothing& clothing) {
  const double through = clothing.upf ? 1.0 / *clothing.upf : 0.0;
  return (1.0 - clothing.coverage) + clothing.coverage * through;
}

double sunscreen_transmission(const Sunscreen& sunscreen, const date::time_zone& zone,
                              std::chrono::sys_seconds utc) {
  using namespace std::chrono;
  const auto local = zone.to_local(utc);
  const auto day = floor<days>(local);
  std::optional<sys_seconds> latest;
  auto consider = [&](minutes local_time_of_day) {
    // The UTC instant this local time denotes today (the earlier one in a repeated hour,
    // the end of the gap in a skipped hour).
    const sys_seconds at = zone.to_sys(day + local_time_of_day, date::choose::earliest);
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

// Parsing state: the file name and how to name a node's position.
struct Ctx {
  std::string file;
  std::string at(const toml::node& n, const std::string& key) const {
    std::ostringstream s;
    s << file << ":" << n.source().begin.line << ": " << key;
    return s.str();
  }
  SourceRef ref(const toml::node& n, const std::string& key) const {
    return SourceRef{file, static_cast<int>(n.source().begin.line), key};
  }
  Error err(const toml::node& n, const std::string& key, const std::string& what) const {
    return make_error(at(n, key) + ": " + what);
  }
};

std::string join(const std::set<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

Status check_keys(const Ctx& ctx, const toml::table& t, const std::string& path, const std::set<std::string>& known) {
  for (auto&& [key, node] : t) {
    const std::string k(key.str());
    if (!known.contains(k)) {
      std::ostringstream s;
      s << ctx.file << ":" << key.source().begin.line << ": " << (path.empty() ? k : path + "." + k)
        << ": unknown key (expected one of: " << join(known) << ")";
      return make_error(s.str());
    }
  }
  return Ok{};
}

std::string sub(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

Result<double> get_number(const Ctx& ctx, const toml::node& n, const std::string& key, double lo, double hi) {
  if (!n.is_number()) return ctx.err(n, key, "expected a number");
  const double v = n.value<double>().value();
  if (!std::isfinite(v) || v < lo || v > hi) {
    std::ostringstream s;
    s << v << " is outside [" << lo << ", " << hi << "]";
    return ctx.err(n, key, s.str());
  }
  return v;
}

Result<std::string> get_string(const Ctx& ctx, const toml::node& n, const std::string& key) {
  if (!n.is_string()) return ctx.err(n, key, "expected a string");
  return *n.value<std::string>();
}

Result<std::vector<std::string>> get_strings(const Ctx& ctx, const toml::node& n, const std::string& key) {
  const toml::array* a = n.as_array();
  if (!a) return ctx.err(n, key, "expected an array of strings");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < a->size(); ++i) {
    auto s = get_string(ctx, *a->get(i), key + "[" + std::to_string(i) + "]");
    if (!s) return s.error();
    if (s->empty()) return ctx.err(*a->get(i), key + "[" + std::to_string(i) + "]", "empty name");
    out.push_back(std::move(*s));
  }
  return out;
}

// A local time of day: a TOML local time (07:30:00) or a string "07:30"; "24:00" when allowed.
Result<minutes> get_time_of_day(const Ctx& ctx, const toml::node& n, const std::string& key, bool allow_24) {
  int h = -1, m = -1;
  if (const auto* t = n.as_time()) {
    const toml::time v = t->get();
    if (v.second != 0 || v.nanosecond != 0) return ctx.err(n, key, "seconds are not supported, use HH:MM");
    h = v.hour;
    m = v.minute;
  } else if (n.is_string()) {
    const std::string s = *n.value<std::string>();
    if (s.size() != 5 || s[2] != ':' || !std::isdigit(static_cast<unsigned char>(s[0])) ||
        !std::isdigit(static_cast<unsigned char>(s[1])) || !std::isdigit(static_cast<unsigned char>(s[3])) ||
        !std::isdigit(static_cast<unsigned char>(s[4])))
      return ctx.err(n, key, "'" + s + "' is not a time of day HH:MM");
    h = (s[0] - '0') * 10 + (s[1] - '0');
    m = (s[3] - '0') * 10 + (s[4] - '0');
  } else {
    return ctx.err(n, key, "expected a time of day (\"HH:MM\" or a TOML local time)");
  }
  const bool is_24 = h == 24 && m == 0;
  if (m > 59 || h > 24 || (h == 24 && !is_24) || (is_24 && !allow_24))
    return ctx.err(n, key, "time of day out of range (00:00 to " + std::string(allow_24 ? "24:00" : "23:59") + ")");
  return minutes(h * 60 + m);
}

Result<int> get_skin_type(const Ctx& ctx, const toml::node& n) {
  static const std::map<std::string, int> roman = {{"I", 1}, {"II", 2}, {"III", 3}, {"IV", 4}, {"V", 5}, {"VI", 6}};
  if (n.is_integer()) {
    const auto v = *n.value<std::int64_t>();
    if (v >= 1 && v <= 6) return static_cast<int>(v);
  } else if (n.is_string()) {
    auto it = roman.find(*n.value<std::string>());
    if (it != roman.end()) return it->second;
  }
  return ctx.err(n, "skin_type", "expected a Fitzpatrick skin type 1..6 or \"I\"..\"VI\"");
}

Result<std::vector<PostureShare>> get_postures(const Ctx& ctx, const toml::table& t, const std::string& path,
                                               bool& found, SourceRef& source) {
  const toml::node* single = t.get("posture");
  const toml::node* mix = t.get("postures");
  found = single || mix;
  if (!found) return std::vector<PostureShare>{};
  if (single && mix) return ctx.err(*mix, sub(path, "postures"), "give either 'posture' or 'postures', not both");
  if (single) {
    source = ctx.ref(*single, sub(path, "posture"));
    auto name = get_string(ctx, *single, sub(path, "posture"));
    if (!name) return name.error();
    if (name->empty()) return ctx.err(*single, sub(path, "posture"), "empty posture name");
    return std::vector<PostureShare>{{*name, 1.0}};
  }
  const std::string key = sub(path, "postures");
  source = ctx.ref(*mix, key);
  const toml::array* a = mix->as_array();
  if (!a || a->empty()) return ctx.err(*mix, key, "expected a non-empty array of { posture = \"...\", weight = w }");
  std::vector<PostureShare> out;
  double total = 0;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const std::string k = key + "[" + std::to_string(i) + "]";
    const toml::table* e = a->get(i)->as_table();
    if (!e) return ctx.err(*a->get(i), k, "expected { posture = \"...\", weight = w }");
    if (auto s = check_keys(ctx, *e, k, {"posture", "weight"}); !s) return s.error();
    const toml::node* p = e->get("posture");
    const toml::node* w = e->get("weight");
    if (!p) return ctx.err(*e, k, "missing key 'posture'");
    if (!w) return ctx.err(*e, k, "missing key 'weight'");
    auto name = get_string(ctx, *p, k + ".posture");
    if (!name) return name.error();
    if (name->empty()) return ctx.err(*p, k + ".posture", "empty posture name");
    auto weight = get_number(ctx, *w, k + ".weight", 0, 1e9);
    if (!weight) return weight.error();
    if (*weight <= 0) return ctx.err(*w, k + ".weight", "a weight must be positive");
    for (const auto& prev : out)
      if (prev.posture == *name) return ctx.err(*p, k + ".posture", "posture '" + *name + "' listed twice");
    out.push_back({*name, *weight});
    total += *weight;
  }
  for (auto& s : out) s.weight /= total;
  return out;
}

Result<Orientation> get_orientation(const Ctx& ctx, const toml::node& n, const std::string& key) {
  static const std::map<std::string, OrientationMode> modes = {{"fixed", OrientationMode::fixed},
                                                               {"facing_sun", OrientationMode::facing_sun},
                                                               {"back_to_sun", OrientationMode::back_to_sun},
                                                               {"random", OrientationMode::random}};
  const toml::table* t = n.as_table();
  if (!t) return ctx.err(n, key, "expected a table { mode = \"fixed|facing_sun|back_to_sun|random\", ... }");
  if (auto s = check_keys(ctx, *t, key, {"mode", "bearing_deg", "bearings"}); !s) return s.error();
  const toml::node* m = t->get("mode");
  if (!m) return ctx.err(n, key, "missing key 'mode'");
  auto mode_name = get_string(ctx, *m, key + ".mode");
  if (!mode_name) return mode_name.error();
  auto it = modes.find(*mode_name);
  if (it == modes.end())
    return ctx.err(*m, key + ".mode", "unknown mode '" + *mode_name + "' (fixed, facing_sun, back_to_sun, random)");
  Orientation o;
  o.mode = it->second;
  const toml::node* b = t->get("bearing_deg");
  const toml::node* k = t->get("bearings");
  if (o.mode == OrientationMode::fixed) {
    if (!b) return ctx.err(n, key, "mode 'fixed' needs 'bearing_deg'");
    auto v = get_number(ctx, *b, key + ".bearing_deg", -360, 360);
    if (!v) return v.error();
    o.bearing_deg = std::fmod(*v + 360.0, 360.0);
  } else if (b) {
    return ctx.err(*b, key + ".bearing_deg", "only mode 'fixed' takes a bearing");
  }
  if (k) {
    if (o.mode != OrientationMode::random) return ctx.err(*k, key + ".bearings", "only mode 'random' takes 'bearings'");
    if (!k->is_integer() || *k->value<std::int64_t>() < 1 || *k->value<std::int64_t>() > 360)
      return ctx.err(*k, key + ".bearings", "expected an integer number of bearings in [1, 360]");
    o.bearings = static_cast<int>(*k->value<std::int64_t>());
  }
  return o;
}

Result<std::vector<Clothing>> get_clothing(const Ctx& ctx, const toml::node& n, const std::string& key) {
  const toml::array* a = n.as_array();
  if (!a) return ctx.err(n, key, "expected an array of { zones = [...], upf = U, coverage = c }");
  std::vector<Clothing> out;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const std::string k = key + "[" + std::to_string(i) + "]";
    const toml::table* e = a->get(i)->as_table();
    if (!e) return ctx.err(*a->get(i), k, "expected a table { zones = [...], upf = U }");
    if (auto s = check_keys(ctx, *e, k, {"garment", "zones", "upf", "opaque", "coverage"}); !s) return s.error();
    Clothing c;
    c.source = ctx.ref(*e, k);
    const toml::node* z = e->get("zones");
    if (!z) return ctx.err(*e, k, "missing key 'zones'");
    auto zones = get_strings(ctx, *z, k + ".zones");
    if (!zones) return zones.error();
    if (zones->empty()) return ctx.err(*z, k + ".zones", "no zones listed");
    c.zones = std::move(*zones);
    if (const toml::node* g = e->get("garment"); g && !g->is_string()) return ctx.err(*g, k + ".garment", "expected a string");
    const toml::node* u = e->get("upf");
    const toml::node* o = e->get("opaque");
    if (u && o) return ctx.err(*o, k + ".opaque", "give either 'upf' or 'opaque = true', not both");
    if (!u && !o) return ctx.err(*e, k, "missing key 'upf' (or 'opaque = true')");
    if (u) {
      auto v = get_number(ctx, *u, k + ".upf", 1, 1e6);
      if (!v) return v.error();
      c.upf = *v;
    } else if (!o->is_boolean() || !*o->value<bool>()) {
      return ctx.err(*o, k + ".opaque", "expected 'opaque = true' (omit it for a garment with a UPF)");
    }
    if (const toml::node* cv = e->get("coverage")) {
      auto v = get_number(ctx, *cv, k + ".coverage", 0, 1);
      if (!v) return v.error();
      c.coverage = *v;
    }
    out.push_back(std::move(c));
  }
  return out;
}

Result<std::optional<Sunscreen>> get_sunscreen(const Ctx& ctx, const toml::node& n, const std::string& key) {
  if (n.is_boolean()) {
    if (*n.value<bool>()) return ctx.err(n, key, "'sunscreen = true' says nothing: give a table { zones, spf, ... }");
    return std::optional<Sunscreen>{};  // `sunscreen = false` cancels the defaults
  }
  const toml::table* t = n.as_table();
  if (!t) return ctx.err(n, key, "expected a table { zones = [...], spf = S, applied_at = [...] } or false");
  if (auto s = check_keys(ctx, *t, key, {"zones", "spf", "efficacy", "applied_at", "reapply_every_min", "lasts_min"}); !s)
    return s.error();
  Sunscreen s;
  s.source = ctx.ref(n, key);
  const toml::node* z = t->get("zones");
  if (!z) return ctx.err(n, key, "missing key 'zones'");
  auto zones = get_strings(ctx, *z, key + ".zones");
  if (!zones) return zones.error();
  if (zones->empty()) return ctx.err(*z, key + ".zones", "no zones listed");
  s.zones = std::move(*zones);
  const toml::node* spf = t->get("spf");
  if (!spf) return ctx.err(n, key, "missing key 'spf'");
  auto spf_v = get_number(ctx, *spf, key + ".spf", 1, 100);
  if (!spf_v) return spf_v.error();
  s.spf = *spf_v;
  if (const toml::node* e = t->get("efficacy")) {
    auto v = get_number(ctx, *e, key + ".efficacy", 0, 1);
    if (!v) return v.error();
    if (*v <= 0) return ctx.err(*e, key + ".efficacy", "efficacy must be in (0, 1]");
    s.efficacy = *v;
  }
  const toml::node* at = t->get("applied_at");
  if (!at) return ctx.err(n, key, "missing key 'applied_at' (local times of application)");
  const toml::array* times = at->as_array();
  if (!times || times->empty()) return ctx.err(*at, key + ".applied_at", "expected a non-empty array of \"HH:MM\"");
  for (std::size_t i = 0; i < times->size(); ++i) {
    const std::string k = key + ".applied_at[" + std::to_string(i) + "]";
    auto v = get_time_of_day(ctx, *times->get(i), k, false);
    if (!v) return v.error();
    if (!s.applied_at.empty() && *v <= s.applied_at.back()) return ctx.err(*times->get(i), k, "times must ascend");
    s.applied_at.push_back(*v);
  }
  if (const toml::node* r = t->get("reapply_every_min")) {
    if (!r->is_integer() || *r->value<std::int64_t>() < 10 || *r->value<std::int64_t>() > 1440)
      return ctx.err(*r, key + ".reapply_every_min", "expected an integer number of minutes in [10, 1440]");
    s.reapply_every = minutes(*r->value<std::int64_t>());
  }
  if (const toml::node* l = t->get("lasts_min")) {
    if (!l->is_integer() || *l->value<std::int64_t>() < 1 || *l->value<std::int64_t>() > 1440)
      return ctx.err(*l, key + ".lasts_min", "expected an integer number of minutes in [1, 1440]");
    s.lasts = minutes(*l->value<std::int64_t>());
  }
  return std::optional<Sunscreen>{std::move(s)};
}

Result<std::vector<exposure::Occluder>> get_occluders(const Ctx& ctx, const toml::node& n, const std::string& key,
                                                      const std::filesystem::path& base_dir) {
  using Kind = exposure::Occluder::Kind;
  static const std::map<std::string, Kind> kinds = {{"cap", Kind::cap}, {"wide_brim_hat", Kind::wide_brim_hat},
                                                    {"parasol", Kind::parasol}, {"wall", Kind::wall},
                                                    {"mesh_file", Kind::mesh_file}};
  // The keys each kind reads; any other key is an error rather than silently ignored.
  static const std::map<Kind, std::set<std::string>> keys = {
      {Kind::cap, {"kind", "brim_width_m"}},
      {Kind::wide_brim_hat, {"kind", "brim_width_m"}},
      {Kind::parasol, {"kind", "radius_m", "height_m", "distance_m", "bearing_deg"}},
      {Kind::wall, {"kind", "height_m", "distance_m", "bearing_deg", "width_m"}},
      {Kind::mesh_file, {"kind", "mesh_path"}}};
  const toml::array* a = n.as_array();
  if (!a) return ctx.err(n, key, "expected an array of { kind = \"cap|wide_brim_hat|parasol|wall|mesh_file\", ... }");
  std::vector<exposure::Occluder> out;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const std::string k = key + "[" + std::to_string(i) + "]";
    const toml::table* e = a->get(i)->as_table();
    if (!e) return ctx.err(*a->get(i), k, "expected a table { kind = ..., ... }");
    const toml::node* kn = e->get("kind");
    if (!kn) return ctx.err(*e, k, "missing key 'kind'");
    auto kind_name = get_string(ctx, *kn, k + ".kind");
    if (!kind_name) return kind_name.error();
    auto it = kinds.find(*kind_name);
    if (it == kinds.end())
      return ctx.err(*kn, k + ".kind", "unknown occluder '" + *kind_name + "' (cap, wide_brim_hat, parasol, wall, mesh_file)");
    exposure::Occluder o;
    o.kind = it->second;
    if (auto s = check_keys(ctx, *e, k, keys.at(o.kind)); !s) return s.error();
    for (auto [name, lo, hi, target] :
         {std::tuple{"brim_width_m", 0.0, 1.0, &o.brim_width_m}, std::tuple{"radius_m", 0.05, 10.0, &o.radius_m},
          std::tuple{"height_m", 0.1, 50.0, &o.height_m}, std::tuple{"distance_m", 0.0, 100.0, &o.distance_m},
          std::tuple{"bearing_deg", -360.0, 360.0, &o.bearing_deg}, std::tuple{"width_m", 0.1, 1000.0, &o.width_m}}) {
      if (const toml::node* v = e->get(name)) {
        auto num = get_number(ctx, *v, k + "." + name, lo, hi);
        if (!num) return num.error();
        *target = *num;
      }
    }
    if (o.kind == Kind::mesh_file) {
      const toml::node* p = e->get("mesh_path");
      if (!p) return ctx.err(*e, k, "kind 'mesh_file' needs 'mesh_path'");
      auto path = get_string(ctx, *p, k + ".mesh_path");
      if (!path) return path.error();
      std::filesystem::path mp(*path);
      o.mesh_path = (mp.is_absolute() ? mp : base_dir / mp).lexically_normal().string();
    }
    out.push_back(std::move(o));
  }
  return out;
}

Result<std::array<bool, 7>> get_days(const Ctx& ctx, const toml::node& n, const std::string& key) {
  static const std::map<std::string, unsigned> names = {{"sun", kSunday},    {"mon", kMonday}, {"tue", kTuesday},
                                                        {"wed", kWednesday}, {"thu", kThursday}, {"fri", kFriday},
                                                        {"sat", kSaturday}};
  std::array<bool, 7> out{};
  if (n.is_string()) {
    const std::string s = *n.value<std::string>();
    if (s == "daily") out.fill(true);
    else if (s == "weekdays") out = {false, true, true, true, true, true, false};
    else if (s == "weekends") out = {true, false, false, false, false, false, true};
    else return ctx.err(n, key, "expected \"daily\", \"weekdays\", \"weekends\" or an array like [\"mon\", \"tue\"]");
    return out;
  }
  auto list = get_strings(ctx, n, key);
  if (!list) return list.error();
  if (list->empty()) return ctx.err(n, key, "no days listed");
  for (const auto& d : *list) {
    auto it = names.find(d);
    if (it == names.end()) return ctx.err(n, key, "unknown day '" + d + "' (mon, tue, wed, thu, fri, sat, sun)");
    out[it->second] = true;
  }
  return out;
}

Result<std::array<bool, 12>> get_months(const Ctx& ctx, const toml::node& n, const std::string& key) {
  const toml::array* a = n.as_array();
  if (!a || a->empty()) return ctx.err(n, key, "expected a non-empty array of months 1..12");
  std::array<bool, 12> out{};
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::node& m = *a->get(i);
    if (!m.is_integer() || *m.value<std::int64_t>() < 1 || *m.value<std::int64_t>() > 12)
      return ctx.err(m, key + "[" + std::to_string(i) + "]", "expected a month 1..12");
    out[static_cast<std::size_t>(*m.value<std::int64_t>() - 1)] = true;
  }
  return out;
}

// Keys a period may take, and the subset that [defaults] may give every period.
const std::set<std::string> kInheritable = {"posture", "postures", "orientation", "clothing", "sunscreen", "occluders", "albedo"};
std::set<std::string> period_keys() {
  std::set<std::string> k = kInheritable;
  for (const char* own : {"name", "start", "end", "days", "months"}) k.insert(own);
  return k;
}

// Reads the inheritable keys of `t` into `p` (those present only).
Status read_settings(const Ctx& ctx, const toml::table& t, const std::string& path, const std::filesystem::path& base_dir,
                     Period& p, bool& has_postures) {
  bool found = false;
  SourceRef posture_source;
  auto postures = get_postures(ctx, t, path, found, posture_source);
  if (!postures) return postures.error();
  if (found) {
    p.postures = std::move(*postures);
    p.postures_source = posture_source;
    has_postures = true;
  }
  if (const toml::node* n = t.get("orientation")) {
    auto o = get_orientation(ctx, *n, sub(path, "orientation"));
    if (!o) return o.error();
    p.orientation = *o;
  }
  if (const toml::node* n = t.get("clothing")) {
    auto c = get_clothing(ctx, *n, sub(path, "clothing"));
    if (!c) return c.error();
    p.clothing = std::move(*c);
  }
  if (const toml::node* n = t.get("sunscreen")) {
    auto s = get_sunscreen(ctx, *n, sub(path, "sunscreen"));
    if (!s) return s.error();
    p.sunscreen = std::move(*s);
  }
  if (const toml::node* n = t.get("occluders")) {
    auto o = get_occluders(ctx, *n, sub(path, "occluders"), base_dir);
    if (!o) return o.error();
    p.occluders = std::move(*o);
  }
  if (const toml::node* n = t.get("albedo")) {
    auto a = get_number(ctx, *n, sub(path, "albedo"), 0, 1);
    if (!a) return a.error();
    p.albedo = *a;
  }
  return Ok{};
}

bool share_a_day(const Period& a, const Period& b) {
  bool day = false, month = false;
  for (std::size_t i = 0; i < 7; ++i) day = day || (a.weekdays[i] && b.weekdays[i]);
  for (std::size_t i = 0; i < 12; ++i) month = month || (a.months[i] && b.months[i]);
  return day && month;
}

Result<Profile> parse_table(const toml::table& root, const std::string& file) {
  const Ctx ctx{file};
  const std::filesystem::path base_dir = std::filesystem::path(file).parent_path();
  if (auto s = check_keys(ctx, root, "", {"name", "description", "timezone", "skin_type", "defaults", "period"}); !s)
    return s.error();
  Profile prof;
  prof.file = file;
  auto root_err = [&](const std::string& what) { return make_error(file + ":1: " + what); };
  const toml::node* name = root.get("name");
  if (!name) return root_err("missing key 'name'");
  auto name_v = get_string(ctx, *name, "name");
  if (!name_v) return name_v.error();
  prof.name = *name_v;
  if (const toml::node* d = root.get("description")) {
    auto v = get_string(ctx, *d, "description");
    if (!v) return v.error();
    prof.description = *v;
  }
  const toml::node* tz = root.get("timezone");
  if (!tz) return root_err("missing key 'timezone' (an IANA zone such as \"Europe/Zurich\")");
  auto tz_v = get_string(ctx, *tz, "timezone");
  if (!tz_v) return tz_v.error();
  try {
    prof.zone = date::locate_zone(*tz_v);
  } catch (const std::exception&) {
    return ctx.err(*tz, "timezone", "unknown time zone '" + *tz_v + "'");
  }
  prof.timezone = *tz_v;
  const toml::node* skin = root.get("skin_type");
  if (!skin) return root_err("missing key 'skin_type' (Fitzpatrick 1..6)");
  auto skin_v = get_skin_type(ctx, *skin);
  if (!skin_v) return skin_v.error();
  prof.skin_type = *skin_v;

  Period defaults;
  bool defaults_have_postures = false;
  if (const toml::node* d = root.get("defaults")) {
    const toml::table* t = d->as_table();
    if (!t) return ctx.err(*d, "defaults", "expected a table");
    if (auto s = check_keys(ctx, *t, "defaults", kInheritable); !s) return s.error();
    if (auto s = read_settings(ctx, *t, "defaults", base_dir, defaults, defaults_have_postures); !s) return s.error();
  }

  const toml::node* periods = root.get("period");
  if (!periods) return root_err("no [[period]] tables: a profile needs at least one period outdoors");
  const toml::array* arr = periods->as_array();
  if (!arr || arr->empty()) return ctx.err(*periods, "period", "expected [[period]] tables");
  const std::set<std::string> known = period_keys();
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const std::string path = "period[" + std::to_string(i) + "]";
    const toml::table* t = arr->get(i)->as_table();
    if (!t) return ctx.err(*arr->get(i), path, "expected a table");
    if (auto s = check_keys(ctx, *t, path, known); !s) return s.error();
    Period p = defaults;
    p.source = ctx.ref(*t, path);
    bool has_postures = defaults_have_postures;
    if (auto s = read_settings(ctx, *t, path, base_dir, p, has_postures); !s) return s.error();
    if (!has_postures) return ctx.err(*t, path, "missing key 'posture' (here or in [defaults])");
    if (const toml::node* n = t->get("name")) {
      auto v = get_string(ctx, *n, path + ".name");
      if (!v) return v.error();
      p.name = *v;
    } else {
      p.name = path;
    }
    const toml::node* start = t->get("start");
    const toml::node* end = t->get("end");
    if (!start) return ctx.err(*t, path, "missing key 'start'");
    if (!end) return ctx.err(*t, path, "missing key 'end'");
    auto start_v = get_time_of_day(ctx, *start, path + ".start", false);
    if (!start_v) return start_v.error();
    auto end_v = get_time_of_day(ctx, *end, path + ".end", true);
    if (!end_v) return end_v.error();
    if (*end_v <= *start_v) return ctx.err(*end, path + ".end", "must be later than 'start' (split a period that crosses midnight)");
    p.start = *start_v;
    p.end = *end_v;
    if (const toml::node* n = t->get("days")) {
      auto d = get_days(ctx, *n, path + ".days");
      if (!d) return d.error();
      p.weekdays = *d;
    }
    if (const toml::node* n = t->get("months")) {
      auto m = get_months(ctx, *n, path + ".months");
      if (!m) return m.error();
      p.months = *m;
    }
    for (std::size_t j = 0; j < prof.periods.size(); ++j) {
      const Period& q = prof.periods[j];
      if (share_a_day(p, q) && p.start < q.end && q.start < p.end) {
        std::ostringstream s;
        s << "overlaps " << q.source.key << " '" << q.name << "' (line " << q.source.line << ") on a common day";
        return ctx.err(*start, path + ".start", s.str());
      }
    }
    prof.periods.push_back(std::move(p));
  }
  return prof;
}

}  // namespace

Result<Profile> parse_profile(std::string_view toml_text, const std::string& file) {
  try {
    toml::table root = toml::parse(toml_text, file);
    return parse_table(root, file);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << file << ":" << e.source().begin.line << ":" << e.source().begin.column << ": " << e.description();
    return make_error(s.str());
  }
}

Result<Profile> load_profile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(path + ": cannot open the profile");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_profile(text.str(), path);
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
