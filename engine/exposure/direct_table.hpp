// DirectTable: a posed body's direct-beam factor max(0, n.s) V(s) per vertex, averaged over a set
// of body-relative sun azimuths and tabulated against the sun's zenith angle (filled lazily,
// linear in between). It turns the K ray casts of a `random`, `facing_sun` or `back_to_sun` minute
// into one lookup: those modes see the sun at body-relative azimuths that do not depend on the
// sun's azimuth, so without world-fixed occluders the factor is a function of the zenith alone.
// Thread safety: each node is initialised once (its own mutex, then a release flag), so the minute
// loop's `add` and a background warmer (engine/pipeline/table_warmer.hpp) may fill nodes at once;
// a reader never sees a half-filled node, and a node's bits do not depend on which thread filled it.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <span>
#include <utility>
#include <vector>

#include "engine/exposure/posed_body.hpp"

namespace uvdose::exposure {

// Fractional part of n x golden ratio, exact in 64-bit fixed point (platform-independent): the
// offsets of successive n fill [0, 1) evenly.
double weyl_fraction(std::uint64_t n);

class DirectTable {
 public:
  // `relative_azimuths_deg`: where the sun is seen, degrees clockwise from the direction the body
  // faces (facing_sun: {0}; back_to_sun: {180}; random: the K bearings k 360/K). With
  // `jitter_span_deg` > 0 each node turns the whole set by its own offset in [0, span) (a Weyl
  // sequence of the node index), as the exact mode turns it by minute. `mask` (empty: all) marks
  // the vertices worth any work. `step_deg` in (0, 10]. `rotation` in [0, 1) turns every node's
  // offset by that fraction of the span (a Cranley-Patterson rotation: the uncertainty Monte Carlo's
  // bearing seed); 0 keeps the offsets of every earlier table.
  DirectTable(std::shared_ptr<const PosedBody> body, std::vector<double> relative_azimuths_deg, double jitter_span_deg,
              double step_deg, std::vector<std::uint8_t> mask, double rotation = 0);
  DirectTable(const DirectTable&) = delete;
  DirectTable& operator=(const DirectTable&) = delete;

  // out[v] += scale * factor(v, zenith_deg) for every vertex (0 where masked); zenith in [0, 90).
  // Returns the number of PosedBody::irradiance calls made to fill nodes (0 once they exist, and
  // when another thread filled them: it then waits for that fill to finish).
  int add(double zenith_deg, double scale, std::span<double> out);

  // The two nodes `add(zenith_deg, ...)` reads; zenith in [0, 90).
  std::pair<std::size_t, std::size_t> nodes_for(double zenith_deg) const;
  std::size_t node_count() const { return node_count_; }
  bool node_ready(std::size_t i) const { return nodes_[i].ready.load(std::memory_order_acquire); }
  // Fills node i unless it is filled (what `add` does on its way). `cancel`, when set, is read
  // between bearings: a fill given up leaves the node empty for the next caller. Returns the
  // PosedBody::irradiance calls made (0 when the node was ready).
  int fill_node(std::size_t i, const std::atomic<bool>* cancel = nullptr);

  double step_deg() const { return step_deg_; }
  std::size_t nodes_filled() const;
  std::size_t bytes() const;  // memory held by the filled nodes

 private:
  struct Node {
    std::atomic<bool> ready{false};  // set (release) once `values` is complete, never cleared
    std::mutex fill;                 // held while the node is filled: one fill per node
    std::vector<float> values;       // per vertex; read only after `ready`
  };

  std::shared_ptr<const PosedBody> body_;
  std::vector<double> azimuths_deg_;
  double jitter_span_deg_;
  double rotation_;
  double step_deg_;
  std::vector<std::uint8_t> mask_;
  std::size_t node_count_ = 0;
  std::unique_ptr<Node[]> nodes_;  // by node index i (zenith i * step); empty until needed
};

}  // namespace uvdose::exposure
