// HTTP webhook delivery of one alert: POST of JSON with an Idempotency-Key header.
#pragma once

#include <chrono>
#include <string>

#include "common/result.hpp"

namespace uvdose::alerts {

struct WebhookTarget {
  std::string name;
  std::string url;  // http://host[:port]/path (plain HTTP; TLS is left to a local proxy)
  std::chrono::milliseconds timeout{5000};
};

struct HttpUrl {
  std::string host;
  int port = 80;
  std::string path = "/";
};
Result<HttpUrl> parse_http_url(const std::string& url);

// Ok when the receiver answered 2xx; the error says what happened otherwise.
Status post_webhook(const WebhookTarget& target, const std::string& json_body, const std::string& idempotency_key);

}  // namespace uvdose::alerts
