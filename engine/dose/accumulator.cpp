// Per-vertex compensated dose sums, zone aggregation, and the exact binary state format.
#include "engine/dose/accumulator.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <sstream>
#include <type_traits>

#include "common/units.hpp"

namespace uvdose::dose {

double jm2_to_sed(double dose_jm2) { return dose_jm2 / units::kJm2PerSed; }

double skin_type_med_jm2(int fitzpatrick_type) {
  if (fitzpatrick_type < 1 || fitzpatrick_type > 6)
    throw std::out_of_range("Fitzpatrick skin type " + std::to_string(fitzpatrick_type) + " is not in [1, 6]");
  return units::kSkinTypeMedJm2[static_cast<std::size_t>(fitzpatrick_type - 1)];
}

double percent_of_med(double dose_jm2, int fitzpatrick_type) {
  return 100.0 * dose_jm2 / skin_type_med_jm2(fitzpatrick_type);
}

Result<DoseAccumulator> DoseAccumulator::create(const geometry::Mesh& mesh) {
  return create(DoseLayout{mesh.vertex_area_m2, mesh.vertex_zone, mesh.zone_names});
}

Result<DoseAccumulator> DoseAccumulator::create(DoseLayout layout) {
  const std::size_t n = layout.vertex_area_m2.size();
  if (layout.vertex_zone.size() != n) {
    std::ostringstream s;
    s << "dose layout: " << n << " vertex areas but " << layout.vertex_zone.size() << " vertex zones";
    return make_error(s.str());
  }
  if (layout.zone_names.size() > 65535) return make_error("dose layout: more than 65535 zones");
  for (std::size_t v = 0; v < n; ++v) {
    if (layout.vertex_zone[v] >= layout.zone_names.size()) {
      std::ostringstream s;
      s << "dose layout: vertex " << v << " has zone " << layout.vertex_zone[v] << " but only "
        << layout.zone_names.size() << " zones are named";
      return make_error(s.str());
    }
    const double a = layout.vertex_area_m2[v];
    if (!std::isfinite(a) || a < 0) {
      std::ostringstream s;
      s << "dose layout: vertex " << v << " has area " << a << " m2";
      return make_error(s.str());
    }
  }
  return DoseAccumulator(std::move(layout));
}

DoseAccumulator::DoseAccumulator(DoseLayout layout) : layout_(std::move(layout)) {
  for (int c = 0; c < kComponentCount; ++c) {
    sum_jm2_[c].assign(vertex_count(), 0.0);
    compensation_jm2_[c].assign(vertex_count(), 0.0);
  }
  index_zones();
}

void DoseAccumulator::index_zones() {
  zone_vertices_.assign(layout_.zone_names.size(), {});
  for (std::size_t v = 0; v < vertex_count(); ++v)
    zone_vertices_[layout_.vertex_zone[v]].push_back(static_cast<std::uint32_t>(v));
}

void DoseAccumulator::add(const dose::VertexIrradiance& irradiance_wm2, double duration_s,
                          const std::vector<std::uint8_t>* vertex_mask) {
  const std::size_t n = vertex_count();
  if (irradiance_wm2.direct_wm2.size() != n || irradiance_wm2.diffuse_wm2.size() != n ||
      irradiance_wm2.reflected_wm2.size() != n || (vertex_mask && vertex_mask->size() != n))
    throw std::invalid_argument("DoseAccumulator::add: irradiance or mask size differs from the vertex count");
  const std::vector<double>* parts[kComponentCount] = {&irradiance_wm2.direct_wm2, &irradiance_wm2.diffuse_wm2,
                                                       &irradiance_wm2.reflected_wm2};
  for (int c = 0; c < kComponentCount; ++c) {
    const double* e = parts[c]->data();
    double* sum = sum_jm2_[c].data();
    double* comp = compensation_jm2_[c].data();
    for (std::size_t v = 0; v < n; ++v) {
      if (vertex_mask && !(*vertex_mask)[v]) continue;
      // Inlined NeumaierSum::add over the structure of arrays.
      const double x = e[v] * duration_s;
      const double t = sum[v] + x;
      if (std::fabs(sum[v]) >= std::fabs(x))
        comp[v] += (sum[v] - t) + x;
      else
        comp[v] += (x - t) + sum[v];
      sum[v] = t;
    }
  }
  exposure_s_.add(duration_s);
  ++additions_;
}

void DoseAccumulator::add_zero_irradiance(double duration_s) {
  exposure_s_.add(duration_s);
  ++additions_;
}

void DoseAccumulator::reset() {
  for (int c = 0; c < kComponentCount; ++c) {
    std::fill(sum_jm2_[c].begin(), sum_jm2_[c].end(), 0.0);
    std::fill(compensation_jm2_[c].begin(), compensation_jm2_[c].end(), 0.0);
  }
  exposure_s_ = {};
  additions_ = 0;
}

bool DoseAccumulator::has_topology_of(const geometry::Mesh& mesh) const {
  return mesh.vertex_count() == vertex_count() && mesh.vertex_zone == layout_.vertex_zone &&
         mesh.zone_names == layout_.zone_names;
}

double DoseAccumulator::vertex_dose_jm2(std::size_t vertex, Component component) const {
  const int c = static_cast<int>(component);
  return sum_jm2_[c].at(vertex) + compensation_jm2_[c][vertex];
}

ComponentDoses DoseAccumulator::vertex_doses(std::size_t vertex) const {
  return {vertex_dose_jm2(vertex, Component::direct), vertex_dose_jm2(vertex, Component::diffuse),
          vertex_dose_jm2(vertex, Component::reflected)};
}

std::optional<std::uint16_t> DoseAccumulator::zone_index(std::string_view name) const {
  for (std::size_t z = 0; z < layout_.zone_names.size(); ++z)
    if (layout_.zone_names[z] == name) return static_cast<std::uint16_t>(z);
  return std::nullopt;
}

ZoneDose DoseAccumulator::zone_dose(std::uint16_t zone) const {
  ZoneDose out;
  out.zone = layout_.zone_names.at(zone);
  const auto& vertices = zone_vertices_[zone];
  out.vertex_count = vertices.size();
  NeumaierSum area, weighted[kComponentCount];
  double max_total = -1;
  for (std::uint32_t v : vertices) {
    const double a = layout_.vertex_area_m2[v];
    area.add(a);
    const ComponentDoses d = vertex_doses(v);
    weighted[0].add(a * d.direct_jm2);
    weighted[1].add(a * d.diffuse_jm2);
    weighted[2].add(a * d.reflected_jm2);
    if (d.total_jm2() > max_total) {
      max_total = d.total_jm2();
      out.max_vertex = v;
    }
  }
  out.area_m2 = area.value();
  out.max_total_jm2 = vertices.empty() ? 0 : max_total;
  if (out.area_m2 > 0) {
    out.mean.direct_jm2 = weighted[0].value() / out.area_m2;
    out.mean.diffuse_jm2 = weighted[1].value() / out.area_m2;
    out.mean.reflected_jm2 = weighted[2].value() / out.area_m2;
  }
  return out;
}

Result<std::vector<ZoneDose>> DoseAccumulator::zone_doses(std::span<const std::string> zones) const {
  std::vector<ZoneDose> out;
  out.reserve(zones.size());
  for (const auto& name : zones) {
    auto z = zone_index(name);
    if (!z) return make_error("dose: no zone named '" + name + "' on this body");
    out.push_back(zone_dose(*z));
  }
  return out;
}

std::vector<ZoneDose> DoseAccumulator::all_zone_doses() const {
  std::vector<ZoneDose> out;
  for (std::size_t z = 0; z < layout_.zone_names.size(); ++z) out.push_back(zone_dose(static_cast<std::uint16_t>(z)));
  return out;
}

double DoseAccumulator::total_area_m2() const {
  NeumaierSum area;
  for (double a : layout_.vertex_area_m2) area.add(a);
  return area.value();
}

// ---- binary state -------------------------------------------------------------------------

namespace {

constexpr char kMagic[8] = {'U', 'V', 'D', 'O', 'S', 'E', 'A', 'C'};

// FNV-1a, 64 bit: detects a truncated or damaged blob (not an adversary).
std::uint64_t fnv1a(std::span<const std::byte> bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::byte b : bytes) {
    h ^= static_cast<std::uint64_t>(b);
    h *= 1099511628211ull;
  }
  return h;
}

class Writer {
 public:
  void u16(std::uint16_t v) { le(v, 2); }
  void u32(std::uint32_t v) { le(v, 4); }
  void u64(std::uint64_t v) { le(v, 8); }
  void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
  void raw(const void* p, std::size_t n) {
    const auto* b = static_cast<const std::byte*>(p);
    out.insert(out.end(), b, b + n);
  }
  // Whole arrays at once: the daemon serialises every profile's state each minute (1.2 MB at
  // 20k vertices), and byte-by-byte appends cost milliseconds there. Same bytes either way.
  template <class T>
  void array_le(const std::vector<T>& values) {
    static_assert(std::is_arithmetic_v<T>);
    if constexpr (std::endian::native == std::endian::little) {
      raw(values.data(), values.size() * sizeof(T));
    } else {
      for (T v : values) {
        if constexpr (std::is_floating_point_v<T>) f64(v);
        else le(v, sizeof(T));
      }
    }
  }
  std::vector<std::byte> out;

 private:
  // Explicit byte order: the blob means the same on any host.
  void le(std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) out.push_back(static_cast<std::byte>((v >> (8 * i)) & 0xff));
  }
};

class Reader {
 public:
  explicit Reader(std::span<const std::byte> in) : in_(in) {}
  bool u16(std::uint16_t& v) { return le(v, 2); }
  bool u32(std::uint32_t& v) { return le(v, 4); }
  bool u64(std::uint64_t& v) { return le(v, 8); }
  bool f64(double& v) {
    std::uint64_t bits;
    if (!u64(bits)) return false;
    v = std::bit_cast<double>(bits);
    return true;
  }
  bool raw(void* p, std::size_t n) {
    if (remaining() < n) return false;
    std::memcpy(p, in_.data() + pos_, n);
    pos_ += n;
    return true;
  }
  std::size_t remaining() const { return in_.size() - pos_; }
  std::size_t position() const { return pos_; }

 private:
  template <class T>
  bool le(T& v, int bytes) {
    if (remaining() < static_cast<std::size_t>(bytes)) return false;
    std::uint64_t x = 0;
    for (int i = 0; i < bytes; ++i) x |= static_cast<std::uint64_t>(in_[pos_ + i]) << (8 * i);
    pos_ += bytes;
    v = static_cast<T>(x);
    return true;
  }
  std::span<const std::byte> in_;
  std::size_t pos_ = 0;
};

}  // namespace

std::vector<std::byte> DoseAccumulator::serialize() const {
  Writer w;
  std::size_t names_bytes = 0;
  for (const auto& name : layout_.zone_names) names_bytes += 4 + name.size();
  w.out.reserve(sizeof kMagic + 8 + names_bytes + 8 + vertex_count() * (2 + 8 + kComponentCount * 16) + 24 + 8);
  w.raw(kMagic, sizeof kMagic);
  w.u32(kFormatVersion);
  w.u32(static_cast<std::uint32_t>(layout_.zone_names.size()));
  for (const auto& name : layout_.zone_names) {
    w.u32(static_cast<std::uint32_t>(name.size()));
    w.raw(name.data(), name.size());
  }
  w.u64(vertex_count());
  w.array_le(layout_.vertex_zone);
  w.array_le(layout_.vertex_area_m2);
  w.f64(exposure_s_.sum);
  w.f64(exposure_s_.compensation);
  w.u64(additions_);
  for (int c = 0; c < kComponentCount; ++c) {
    w.array_le(sum_jm2_[c]);
    w.array_le(compensation_jm2_[c]);
  }
  w.u64(fnv1a(w.out));
  return std::move(w.out);
}

Result<DoseAccumulator> DoseAccumulator::deserialize(std::span<const std::byte> blob) {
  auto fail = [](const std::string& what) { return make_error("dose state: " + what); };
  if (blob.size() < sizeof kMagic + 4 + 8) return fail("truncated (" + std::to_string(blob.size()) + " bytes)");
  Reader r(blob);
  char magic[8];
  r.raw(magic, sizeof magic);
  if (std::memcmp(magic, kMagic, sizeof magic) != 0) return fail("not a uvdose dose state (bad magic)");
  std::uint32_t version = 0;
  r.u32(version);
  if (version != kFormatVersion)
    return fail("format version " + std::to_string(version) + " is not supported (this build reads " +
                std::to_string(kFormatVersion) + ")");
  {
    Reader tail(blob.subspan(blob.size() - 8));
    std::uint64_t stored = 0;
    tail.u64(stored);
    if (stored != fnv1a(blob.first(blob.size() - 8))) return fail("checksum mismatch (damaged or truncated)");
  }
  const std::size_t body_end = blob.size() - 8;
  auto truncated = [&] { return fail("truncated at byte " + std::to_string(r.position())); };
  DoseLayout layout;
  std::uint32_t zones = 0;
  if (!r.u32(zones)) return truncated();
  if (zones > 65535) return fail("zone count " + std::to_string(zones) + " out of range");
  for (std::uint32_t z = 0; z < zones; ++z) {
    std::uint32_t len = 0;
    if (!r.u32(len) || len > r.remaining()) return truncated();
    std::string name(len, '\0');
    r.raw(name.data(), len);
    layout.zone_names.push_back(std::move(name));
  }
  std::uint64_t n = 0;
  if (!r.u64(n)) return truncated();
  // 2 + 8 + 3 x 16 bytes per vertex must fit in what is left before the checksum.
  const std::size_t fixed_after = 8 + 8 + 8;
  if (n > (r.remaining() - std::min(r.remaining(), fixed_after)) / 58) return truncated();
  layout.vertex_zone.resize(n);
  layout.vertex_area_m2.resize(n);
  for (auto& z : layout.vertex_zone) r.u16(z);
  for (auto& a : layout.vertex_area_m2) r.f64(a);
  auto created = create(std::move(layout));
  if (!created) return fail(created.message());
  DoseAccumulator acc = std::move(created.value());
  if (!r.f64(acc.exposure_s_.sum) || !r.f64(acc.exposure_s_.compensation) || !r.u64(acc.additions_))
    return truncated();
  for (int c = 0; c < kComponentCount; ++c) {
    for (auto& s : acc.sum_jm2_[c])
      if (!r.f64(s)) return truncated();
    for (auto& s : acc.compensation_jm2_[c])
      if (!r.f64(s)) return truncated();
  }
  if (r.position() != body_end)
    return fail(std::to_string(body_end - r.position()) + " unexpected bytes before the checksum");
  return acc;
}

}  // namespace uvdose::dose
