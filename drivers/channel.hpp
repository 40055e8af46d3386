// What every driver does with a value once it has one off the wire: scale and offset, calibrate,
// check saturation, range and staleness, and say so in a ChannelReading. Also the reconnect
// backoff all drivers share, and the station site that calibration tables need the sun for.
#pragma once

#include <algorithm>
#include <chrono>
#include <functional>
#include <optional>
#include <string>

#include "drivers/calibration.hpp"
#include "drivers/reading.hpp"

namespace uvdose::drivers {

struct ChannelSpec {
  std::string name;
  ChannelRole role = ChannelRole::other;
  ChannelUnit unit = ChannelUnit::wm2;  // of raw x scale + offset
  double scale = 1.0;
  double offset = 0.0;
  ChannelCalibration calibration;
  std::optional<double> valid_min;       // calibrated value bounds
  std::optional<double> valid_max;
  std::optional<double> saturation_raw;  // decoded raw value at or above which the device saturates
  double stale_after_s = 0;              // 0: never stale

  ChannelUnit calibrated_unit() const { return calibration.unit.value_or(unit); }
};

// Solar zenith angle at an instant, for calibration tables (empty when the station is unknown).
using ZenithFunction = std::function<double(UtcMillis)>;

class ChannelEvaluator {
 public:
  explicit ChannelEvaluator(ChannelSpec spec) : spec_(std::move(spec)) {}
  const ChannelSpec& spec() const { return spec_; }

  // `raw` as decoded from the device; `raw_key` identifies the bytes it came from (for staleness).
  ChannelReading evaluate(double raw, const std::string& raw_key, UtcMillis now, std::optional<double> zenith_deg,
                          double ozone_du);
  ChannelReading failed(ChannelStatus status, std::string detail) const;

 private:
  ChannelSpec spec_;
  std::optional<std::string> last_raw_key_;
  UtcMillis unchanged_since_{};
};

// Reconnect attempts: the first one is at the next poll; after each failed attempt the wait
// doubles from min to max. A successful exchange resets it. Times are on the driver's clock.
class ReconnectBackoff {
 public:
  ReconnectBackoff(std::chrono::milliseconds min_wait, std::chrono::milliseconds max_wait)
      : min_(min_wait), max_(max_wait), wait_(min_wait) {}
  bool due(UtcMillis now) const { return now >= next_attempt_; }
  void failed(UtcMillis now) {
    next_attempt_ = now + wait_;
    wait_ = std::min(wait_ * 2, max_);
  }
  void succeeded() {
    wait_ = min_;
    next_attempt_ = UtcMillis{};
  }
  UtcMillis next_attempt() const { return next_attempt_; }
  std::chrono::milliseconds current_wait() const { return wait_; }

 private:
  std::chrono::milliseconds min_, max_, wait_;
  UtcMillis next_attempt_{};
};

// Settings every driver has besides its transport and channel sources.
struct InstrumentCommon {
  std::string name;
  int timeout_ms = 1000;             // response timeout per request
  int reconnect_min_ms = 1000;
  int reconnect_max_ms = 60000;
  double ozone_du = 300;             // total ozone for calibration tables
  TemperatureBand temperature_band;  // applies when a temperature source is configured
};

// Files an evaluated source into `reading`: a UV channel, or the detector temperature (a usable
// value sets the temperature and its band flag; a failed one leaves the temperature unknown).
void file_source(Reading& reading, ChannelReading evaluated, bool is_temperature, const TemperatureBand& band);

}  // namespace uvdose::drivers
