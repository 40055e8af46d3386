// post_webhook over cpp-httplib's client.
#include "daemon/alerts/webhook.hpp"

#include <httplib.h>

namespace uvdose::alerts {

Result<HttpUrl> parse_http_url(const std::string& url) {
  const std::string scheme = "http://";
  if (url.rfind(scheme, 0) != 0) return make_error("webhook url '" + url + "': only http:// is supported");
  std::string rest = url.substr(scheme.size());
  HttpUrl u;
  const auto slash = rest.find('/');
  std::string authority = rest.substr(0, slash);
  u.path = slash == std::string::npos ? "/" : rest.substr(slash);
  const auto colon = authority.rfind(':');
  if (colon != std::string::npos) {
    try {
      std::size_t used = 0;
      u.port = std::stoi(authority.substr(colon + 1), &used);
      if (used != authority.size() - colon - 1 || u.port <= 0 || u.port > 65535) throw std::out_of_range("port");
    } catch (const std::exception&) {
      return make_error("webhook url '" + url + "': bad port");
    }
    authority = authority.substr(0, colon);
  }
  if (authority.empty()) return make_error("webhook url '" + url + "': no host");
  u.host = authority;
  return u;
}

Status post_webhook(const WebhookTarget& target, const std::string& json_body, const std::string& idempotency_key) {
  auto url = parse_http_url(target.url);
  if (!url) return url.error();
  httplib::Client client(url->host, url->port);
  const auto secs = std::chrono::duration_cast<std::chrono::seconds>(target.timeout);
  const auto usecs = std::chrono::duration_cast<std::chrono::microseconds>(target.timeout - secs);
  client.set_connection_timeout(secs.count(), usecs.count());
  client.set_read_timeout(secs.count(), usecs.count());
  client.set_write_timeout(secs.count(), usecs.count());
  httplib::Headers headers = {{"Idempotency-Key", idempotency_key}, {"User-Agent", "uvdosed"}};
  auto res = client.Post(url->path.c_str(), headers, json_body, "application/json");
  if (!res) return make_error("webhook " + target.name + ": " + httplib::to_string(res.error()));
  if (res->status < 200 || res->status >= 300)
    return make_error("webhook " + target.name + ": HTTP " + std::to_string(res->status));
  return Ok{};
}

}  // namespace uvdose::alerts
