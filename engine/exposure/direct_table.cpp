// DirectTable: lazily filled zenith nodes of the azimuth-averaged direct-beam factor, each from
// PosedBody::irradiance with a unit direct beam, and the linear interpolation between them.
#include "engine/exposure/direct_table.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace uvdose::exposure {

double weyl_fraction(std::uint64_t n) {
  const std::uint64_t weyl = n * 0x9E3779B97F4A7C15ull;
  return static_cast<double>(weyl >> 11) * 0x1.0p-53;
}

DirectTable::DirectTable(std::shared_ptr<const PosedBody> body, std::vector<double> relative_azimuths_deg,
                         double jitter_span_deg, double step_deg, std::vector<std::uint8_t> mask, double rotation)
    : body_(std::move(body)),
      azimuths_deg_(std::move(relative_azimuths_deg)),
      jitter_span_deg_(jitter_span_deg),
      rotation_(rotation),
      step_deg_(step_deg),
      mask_(std::move(mask)) {
  if (!body_) throw std::invalid_argument("DirectTable: no body");
  if (azimuths_deg_.empty()) throw std::invalid_argument("DirectTable: no azimuths");
  if (!(step_deg_ > 0 && step_deg_ <= 10)) throw std::invalid_argument("DirectTable: step_deg outside (0, 10]");
  if (!mask_.empty() && mask_.size() != body_->mesh().vertex_count())
    throw std::invalid_argument("DirectTable: mask size != vertex count");
  node_count_ = static_cast<std::size_t>(std::ceil(90.0 / step_deg_)) + 1;
  nodes_ = std::make_unique<Node[]>(node_count_);
}

int DirectTable::fill_node(std::size_t i, const std::atomic<bool>* cancel) {
  if (i >= node_count_) throw std::out_of_range("DirectTable::fill_node: no such node");
  Node& node = nodes_[i];
  if (node.ready.load(std::memory_order_acquire)) return 0;
  std::lock_guard lock(node.fill);
  if (node.ready.load(std::memory_order_relaxed)) return 0;  // filled while this thread waited
  // The node at or past the horizon is evaluated just above it: a sun at zenith 90 counts as set,
  // yet the factor of a vertical face tends to n.s there, not to 0.
  const double zenith_deg = std::min(static_cast<double>(i) * step_deg_, std::nextafter(90.0, 0.0));
  const double fraction = rotation_ > 0 ? std::fmod(weyl_fraction(i) + rotation_, 1.0) : weyl_fraction(i);
  const double offset_deg = jitter_span_deg_ > 0 ? fraction * jitter_span_deg_ : 0.0;
  sky::Components unit_beam;
  unit_beam.direct_normal_wm2 = 1.0;
  const std::size_t n = body_->mesh().vertex_count();
  std::vector<double> sum(n, 0.0);
  VertexIrradiance scratch;  // per fill: two threads may fill two nodes at once
  int calls = 0;
  for (double psi : azimuths_deg_) {
    if (cancel && cancel->load(std::memory_order_relaxed)) return calls;  // given up: the node stays empty
    // Bearing 0 with the sun at azimuth psi is the body seeing the sun at psi from its front.
    body_->irradiance(SunGeometry{zenith_deg, psi + offset_deg}, 0.0, unit_beam, mask_.empty() ? nullptr : &mask_, scratch);
    ++calls;
    for (std::size_t v = 0; v < n; ++v) sum[v] += scratch.direct_wm2[v];
  }
  const double inv = 1.0 / static_cast<double>(azimuths_deg_.size());
  node.values.resize(n);
  for (std::size_t v = 0; v < n; ++v) node.values[v] = static_cast<float>(sum[v] * inv);
  node.ready.store(true, std::memory_order_release);
  return calls;
}

std::pair<std::size_t, std::size_t> DirectTable::nodes_for(double zenith_deg) const {
  if (!(zenith_deg >= 0 && zenith_deg < 90)) throw std::invalid_argument("DirectTable: zenith outside [0, 90)");
  const auto i = std::min(static_cast<std::size_t>(zenith_deg / step_deg_), node_count_ - 2);
  return {i, i + 1};
}

int DirectTable::add(double zenith_deg, double scale, std::span<double> out) {
  if (!(zenith_deg >= 0 && zenith_deg < 90)) throw std::invalid_argument("DirectTable::add: zenith outside [0, 90)");
  if (out.size() != body_->mesh().vertex_count()) throw std::invalid_argument("DirectTable::add: out size != vertex count");
  const double x = zenith_deg / step_deg_;
  const auto i = std::min(static_cast<std::size_t>(x), node_count_ - 2);
  const double f = x - static_cast<double>(i);
  const int calls = fill_node(i) + fill_node(i + 1);
  const std::vector<float>& a = nodes_[i].values;
  const std::vector<float>& b = nodes_[i + 1].values;
  const double wa = scale * (1.0 - f), wb = scale * f;
  for (std::size_t v = 0; v < out.size(); ++v) out[v] += wa * a[v] + wb * b[v];
  return calls;
}

std::size_t DirectTable::nodes_filled() const {
  std::size_t filled = 0;
  for (std::size_t i = 0; i < node_count_; ++i) filled += node_ready(i) ? 1 : 0;
  return filled;
}

std::size_t DirectTable::bytes() const { return nodes_filled() * body_->mesh().vertex_count() * sizeof(float); }

}  // namespace uvdose::exposure
