// The [http] table: one definition of a loopback bind (parsed addresses, not prefixes) shared
// with the server, and tokens that are real secrets (16 or more characters, none blank).
#include <gtest/gtest.h>

#include "daemon/config/daemon_config.hpp"

namespace uvdose::config {
namespace {

Result<DaemonConfig> with_http(const std::string& http) {
  const std::string text = "[station]\nlatitude_deg = 46.8\nlongitude_deg = 6.9\n[storage]\ndatabase = \"/tmp/x.db\"\n[http]\n" + http;
  return parse_daemon_config(toml::parse(text), "uvdosed.toml");
}

TEST(DaemonConfigHttp, LoopbackIsAParsedAddressNotAPrefix) {
  EXPECT_TRUE(is_loopback_bind("127.0.0.1"));
  EXPECT_TRUE(is_loopback_bind("127.0.0.2"));
  EXPECT_TRUE(is_loopback_bind("127.255.255.254"));
  EXPECT_TRUE(is_loopback_bind("::1"));
  EXPECT_TRUE(is_loopback_bind("localhost"));
  EXPECT_FALSE(is_loopback_bind("127.evil.example"));
  EXPECT_FALSE(is_loopback_bind("127.0.0.1.evil.example"));
  EXPECT_FALSE(is_loopback_bind("0.0.0.0"));
  EXPECT_FALSE(is_loopback_bind("::"));
  EXPECT_FALSE(is_loopback_bind("128.0.0.1"));
  EXPECT_FALSE(is_loopback_bind(""));
}

TEST(DaemonConfigHttp, ANetworkBindNeedsAToken) {
  auto c = with_http("bind = \"127.evil.example\"\n");
  ASSERT_FALSE(c);
  EXPECT_NE(c.message().find("uvdosed.toml:7: http.bind: binding 127.evil.example requires http.token"), std::string::npos)
      << c.message();
  EXPECT_TRUE(with_http("bind = \"127.0.0.2\"\n")) << "another loopback address needs no token";
  EXPECT_TRUE(with_http("bind = \"0.0.0.0\"\ntoken = \"0123456789abcdef\"\n"));
}

TEST(DaemonConfigHttp, BlankOrShortTokensAreRefused) {
  for (const char* token : {"                ", "0123456789abcde", "0123456789 abcdef", "0123456789abcdef\t"}) {
    auto c = with_http(std::string("bind = \"0.0.0.0\"\ntoken = \"") + token + "\"\n");
    ASSERT_FALSE(c) << "'" << token << "'";
    EXPECT_NE(c.message().find("http.token: a token needs at least 16 characters and no spaces"), std::string::npos)
        << c.message();
  }
  // A short token is refused on loopback too: it would guard acknowledging alerts.
  EXPECT_FALSE(with_http("token = \"short\"\n"));
}

}  // namespace
}  // namespace uvdose::config
