// Fault injection for the simulated instrument, settable at run time from any thread: each
// fault has a probability per request (1 = every request; stuck and disconnect are states).
#pragma once

#include <array>
#include <cstdint>
#include <mutex>
#include <optional>
#include <random>
#include <string_view>

#include "common/result.hpp"

namespace uvdose::drivers::sim {

enum class Fault {
  no_response,    // the request is swallowed
  late_response,  // the answer comes after FaultParameters::late_ms
  corrupt_crc,    // RTU: frame CRC wrong; line dialect: checksum wrong; TCP: MBAP header wrong
  garbage,        // random bytes instead of the answer
  exception,      // Modbus exception FaultParameters::exception_code (Modbus only)
  stuck_value,    // values freeze at the sample taken when the fault started
  out_of_range,   // irradiances replaced by FaultParameters::out_of_range_wm2
  disconnect,     // the device goes away (TCP: closed and not listening; pty: hung up and removed)
  wrong_unit      // Modbus: a well-formed answer from another unit id (a gateway's other device)
};
inline constexpr std::size_t kFaultCount = 9;

std::string_view to_string(Fault f);
std::optional<Fault> fault_from_string(std::string_view text);

struct FaultParameters {
  int late_ms = 1500;
  int exception_code = 4;           // SLAVE_OR_SERVER_FAILURE
  double out_of_range_wm2 = 99.0;   // far above any real erythemal irradiance (~0.6 W/m2)
  int disconnect_ms = 3000;         // outage length when a disconnect is drawn with probability < 1
};

// What the server does with one request.
struct FaultDecision {
  std::optional<Fault> response;  // no_response, late_response, corrupt_crc, garbage, exception or wrong_unit
  bool stuck = false;
  bool out_of_range = false;
  bool disconnect_now = false;    // a drawn (probability < 1) outage starts with this request
};

class FaultInjector {
 public:
  explicit FaultInjector(std::uint64_t seed = 1) : rng_(seed) {}

  void set(Fault f, double probability = 1.0);
  void clear(Fault f) { set(f, 0.0); }
  void clear_all();
  void set_parameters(const FaultParameters& p);
  FaultParameters parameters() const;
  double probability(Fault f) const;
  // True while a disconnect is set with probability 1 (a state, not a draw).
  bool held_disconnected() const { return probability(Fault::disconnect) >= 1.0; }
  // Increases on every change, so a server can acknowledge that it has applied a change.
  std::uint64_t generation() const;

  FaultDecision decide();

 private:
  mutable std::mutex mutex_;
  std::array<double, kFaultCount> probability_{};
  FaultParameters parameters_;
  std::uint64_t generation_ = 0;
  std::mt19937_64 rng_;
};

// "no_response:0.1,garbage:0.05,stuck_value" (probability 1 when omitted); "" or "none" clears.
Status apply_fault_spec(FaultInjector& faults, std::string_view spec);

}  // namespace uvdose::drivers::sim
