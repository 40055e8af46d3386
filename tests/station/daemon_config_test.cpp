// The [http] table: one definition of a loopback bind (parsed addresses, not prefixes) shared
// with the server, and tokens that are real secrets (16 or more characters, none blank). One
// validation for --check-config, start and reload (resolutions, alert zones); the keys a reload
// cannot apply; [log] and the spill directory; how long an alert stays active; [reports].
#include <gtest/gtest.h>

#include "station/daemon_config.hpp"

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

// Issue 25, items 9 and 11: allowed_hosts names hosts only; a dotted quad must be an address.
TEST(DaemonConfigHttp, AllowedHostsAreNamesAndADottedBindIsAnAddress) {
  auto c = with_http("allowed_hosts = [\"UV.Station.Example\"]\n");
  ASSERT_TRUE(c) << c.message();
  EXPECT_EQ(c->http.allowed_hosts, std::vector<std::string>{"uv.station.example"});
  auto bad = with_http("allowed_hosts = [\"evil.example/path\"]\n");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.message().find("http.allowed_hosts: 'evil.example/path' is not a host name"), std::string::npos) << bad.message();
  auto quad = with_http("bind = \"999.1.1.1\"\ntoken = \"0123456789abcdef\"\n");
  ASSERT_FALSE(quad);
  EXPECT_NE(quad.message().find("http.bind: '999.1.1.1' is not an IPv4 address"), std::string::npos) << quad.message();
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

Result<DaemonConfig> with_tables(const std::string& tables) {
  const std::string text = "[station]\nlatitude_deg = 46.8\nlongitude_deg = 6.9\n[storage]\ndatabase = \"/tmp/x.db\"\n" + tables;
  return parse_daemon_config(toml::parse(text), "uvdosed.toml");
}

// --check-config once approved what the start refused: both go through this parse now.
TEST(DaemonConfigValidation, ResolutionAndAlertZonesAreCheckedWhereTheyAreWritten) {
  auto c = with_tables("[engine]\nresolution = \"ultra\"\n");
  ASSERT_FALSE(c);
  EXPECT_NE(c.message().find("uvdosed.toml:7: engine.resolution"), std::string::npos) << c.message();
  EXPECT_TRUE(with_tables("[engine]\nresolution = \"medium\"\n"));
  for (const char* zone : {"tail", "nosee"}) {
    auto a = with_tables(std::string("[[alert]]\nname = \"a\"\nzone = \"") + zone + "\"\nthreshold = 1\n");
    ASSERT_FALSE(a) << zone;
    EXPECT_NE(a.message().find(std::string("uvdosed.toml:8: alert[0].zone: no zone '") + zone + "' on the body"), std::string::npos)
        << a.message();
  }
  EXPECT_TRUE(with_tables("[[alert]]\nname = \"a\"\nzone = \"nose\"\nthreshold = 1\n"));
  // Zones are those of the configured body: MakeHuman's by default, the parametric body's on request.
  EXPECT_TRUE(with_tables("[[alert]]\nname = \"a\"\nzone = \"buttock_left\"\nthreshold = 1\n"));
  EXPECT_FALSE(with_tables("[[alert]]\nname = \"a\"\nzone = \"head_top\"\nthreshold = 1\n"));
  EXPECT_TRUE(with_tables("[engine]\nbody = \"parametric\"\n[[alert]]\nname = \"a\"\nzone = \"head_top\"\nthreshold = 1\n"));
  auto body = with_tables("[engine]\nbody = \"doll\"\n");
  ASSERT_FALSE(body);
  EXPECT_NE(body.message().find("engine.body"), std::string::npos) << body.message();
  // A resolution of the other body is refused for this one, naming the key.
  auto res = with_tables("[engine]\nbody = \"makehuman\"\nresolution = \"60000\"\n");
  ASSERT_FALSE(res);
  EXPECT_NE(res.message().find("engine.resolution"), std::string::npos) << res.message();
}

// Without a resolution each body gets its own default: MakeHuman's full mesh (the decimated levels
// are 3-8 % RMS off on lit zones), the parametric body's "standard" (it has no "full").
TEST(DaemonConfigValidation, EachBodyDefaultsToItsFullResolution) {
  auto makehuman = with_tables("");
  ASSERT_TRUE(makehuman) << makehuman.message();
  EXPECT_EQ(makehuman->engine.resolution, "full");
  auto parametric = with_tables("[engine]\nbody = \"parametric\"\n");
  ASSERT_TRUE(parametric) << parametric.message();
  EXPECT_EQ(parametric->engine.resolution, "standard");
}

TEST(DaemonConfigValidation, AnAlertLastsToTheEndOfItsDayOrUntilAcknowledged) {
  auto c = with_tables("[[alert]]\nname = \"a\"\nthreshold = 1\n[[alert]]\nname = \"b\"\nthreshold = 1\nuntil = \"acknowledged\"\n");
  ASSERT_TRUE(c) << c.message();
  EXPECT_EQ(c->alerts.at(0).until, AlertLifetime::day_end);
  EXPECT_EQ(c->alerts.at(1).until, AlertLifetime::acknowledged);
  auto bad = with_tables("[[alert]]\nname = \"a\"\nthreshold = 1\nuntil = \"forever\"\n");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.message().find("until"), std::string::npos) << bad.message();
}

// unit = "ratio": a zone's dose over the ambient outdoor dose, in (0, 10]; anything else is refused
// naming the file, line and key, with the range.
TEST(DaemonConfigValidation, ARatioDoseRuleTakesAnExposureRatioInItsRange) {
  auto c = with_tables("[[alert]]\nname = \"shoulders\"\nunit = \"ratio\"\nthreshold = 0.8\n");
  ASSERT_TRUE(c) << c.message();
  EXPECT_EQ(c->alerts.at(0).unit, DoseUnit::ratio);
  EXPECT_DOUBLE_EQ(c->alerts.at(0).threshold, 0.8);
  EXPECT_DOUBLE_EQ(threshold_jm2(c->alerts.at(0), 2, 500), 400);  // 0.8 of the ambient so far
  EXPECT_DOUBLE_EQ(threshold_jm2(c->alerts.at(0), 2, 0), 0);
  for (const char* bad : {"0", "-0.5", "11", "1e300", "nan", "inf", "\"0.8\""}) {
    auto b = with_tables(std::string("[[alert]]\nname = \"r\"\nunit = \"ratio\"\nthreshold = ") + bad + "\n");
    ASSERT_FALSE(b) << bad;
    EXPECT_NE(b.message().find("uvdosed.toml:9: alert[0].threshold: "), std::string::npos) << bad << ": " << b.message();
    if (bad[0] != '"') {
      EXPECT_NE(b.message().find("is outside [1e-06, 10]"), std::string::npos) << bad << ": " << b.message();
    }
  }
  auto unit = with_tables("[[alert]]\nname = \"r\"\nunit = \"percent\"\nthreshold = 1\n");
  ASSERT_FALSE(unit);
  EXPECT_NE(unit.message().find("alert[0].unit"), std::string::npos) << unit.message();
  EXPECT_NE(unit.message().find("ratio"), std::string::npos) << unit.message();  // the choices are named
}

TEST(DaemonConfigValidation, ADoseRuleFiresOnItsValueOrItsUpperBoundAndABadOnIsNamed) {
  auto c = with_tables("[[alert]]\nname = \"a\"\nthreshold = 1\n[[alert]]\nname = \"b\"\nthreshold = 1\non = \"upper\"\n");
  ASSERT_TRUE(c) << c.message();
  EXPECT_EQ(c->alerts.at(0).on, AlertRule::On::value);
  EXPECT_EQ(c->alerts.at(1).on, AlertRule::On::upper);
  auto bad = with_tables("[[alert]]\nname = \"a\"\nthreshold = 1\non = \"lower\"\n");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.message().find("uvdosed.toml"), std::string::npos) << bad.message();
  EXPECT_NE(bad.message().find("on"), std::string::npos) << bad.message();
  EXPECT_NE(bad.message().find("lower"), std::string::npos) << bad.message();
  // A UVI rule has no band: `on` there is an unknown key.
  EXPECT_FALSE(with_tables("[[alert]]\nname = \"u\"\nkind = \"uvi\"\nthreshold = 6\non = \"upper\"\n"));
}

TEST(DaemonConfigValidation, UncertaintyFiguresAreFiniteAndNonNegativeAndNamed) {
  auto ok = with_tables("[sky]\nalbedo_uncertainty = 0.05\n[[instrument]]\nname = \"s\"\ndriver = \"simulated\"\n"
                        "calibration_uncertainty_pct = 3.5\ncosine_error_table = [[0, 1.0], [70, 4.0]]\n");
  ASSERT_TRUE(ok) << ok.message();
  const dose::UncertaintySettings s = budget_settings(*ok);
  EXPECT_DOUBLE_EQ(s.calibration_pct, 3.5);
  EXPECT_DOUBLE_EQ(s.albedo_uncertainty, 0.05);
  ASSERT_EQ(s.cosine_table.size(), 2u);
  EXPECT_DOUBLE_EQ(dose::cosine_error_pct_at(s, 35), 2.5);
  for (const char* bad : {"[sky]\nalbedo_uncertainty = nan\n", "[sky]\nalbedo_uncertainty = -0.1\n",
                          "[[instrument]]\nname = \"s\"\ndriver = \"simulated\"\ncalibration_uncertainty_pct = inf\n",
                          "[[instrument]]\nname = \"s\"\ndriver = \"simulated\"\ncosine_error_pct = -2\n"}) {
    auto c = with_tables(bad);
    ASSERT_FALSE(c) << bad;
    EXPECT_NE(c.message().find("uvdosed.toml"), std::string::npos) << c.message();
  }
}

TEST(DaemonConfigValidation, AReloadNamesTheKeysThatNeedARestart) {
  auto a = with_tables("[http]\nport = 8080\ntoken = \"0123456789abcdef\"\n");
  auto b = with_tables("[http]\nport = 8081\ntoken = \"fedcba9876543210\"\n[engine]\nresolution = \"medium\"\n[sky]\nalbedo = 0.1\n");
  ASSERT_TRUE(a && b);
  // albedo 0.1 is applied, but it would give the body's view factors another ground side (1/4 of the
  // directions against grass's 1/8), and the body is built once: that is named too.
  EXPECT_EQ(keys_needing_restart(*a, *b), (std::vector<std::string>{"[http] port", "[engine] resolution",
                                                                     "[engine] ground_directions (or the albedo that sizes it)"}));
  EXPECT_TRUE(keys_needing_restart(*a, *a).empty());
  auto token_only = with_tables("[http]\nport = 8080\ntoken = \"fedcba9876543210\"\n");
  ASSERT_TRUE(token_only);
  EXPECT_TRUE(keys_needing_restart(*a, *token_only).empty()) << "a new token is applied, not refused";
}

// Issue 25, item 10: a token change bundled with a restart-only key is applied; the port is kept.
TEST(DaemonConfigValidation, AReloadKeepsTheRestartKeysAndAppliesTheRest) {
  auto running = with_tables("[http]\nport = 8080\ntoken = \"0123456789abcdef\"\n");
  auto next = with_tables("[http]\nport = 8081\ntoken = \"fedcba9876543210\"\n[engine]\nresolution = \"medium\"\n[sky]\nalbedo = 0.1\n");
  ASSERT_TRUE(running && next);
  EXPECT_EQ(keep_restart_keys(*running, *next), (std::vector<std::string>{"[http] port", "[engine] resolution",
                                                                         "[engine] ground_directions (or the albedo that sizes it)"}));
  EXPECT_EQ(next->http.port, 8080);
  EXPECT_EQ(next->engine.ground_directions_used, running->engine.ground_directions_used);
  EXPECT_EQ(running->engine.ground_directions_used, 32);  // grass, 256 directions: 1/8
  EXPECT_EQ(next->engine.resolution, running->engine.resolution);
  EXPECT_EQ(next->http.token, "fedcba9876543210");
  EXPECT_DOUBLE_EQ(next->sky.albedo, 0.1);
  EXPECT_TRUE(keep_restart_keys(*running, *next).empty()) << "once kept, nothing differs";
}

TEST(DaemonConfigValidation, LogLevelAndSpillDirectory) {
  auto d = parse_daemon_config(toml::parse("[station]\nlatitude_deg = 46.8\nlongitude_deg = 6.9\n[storage]\ndatabase = \"db/x.db\"\n"
                                           "spill_dir = \"/mnt/spill\"\n[log]\nlevel = \"debug\"\n"),
                               "/etc/uvdose/uvdosed.toml");
  ASSERT_TRUE(d) << d.message();
  EXPECT_EQ(d->log.level, "debug");
  EXPECT_EQ(d->storage.spill_dir, "/mnt/spill");
  EXPECT_EQ(d->storage.database, "/etc/uvdose/db/x.db");
  auto bad = with_tables("[log]\nlevel = \"loud\"\n");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.message().find("log.level"), std::string::npos) << bad.message();
}

// The ozone of the clear-sky bound on the beam: [sky] ozone_du, else the simulated station's own.
TEST(DaemonConfigValidation, TheBeamBoundsOzoneIsTheSkysOrTheInstrumentsLowest) {
  const std::string base = "[station]\nlatitude_deg = 46.8\nlongitude_deg = 6.9\n[storage]\ndatabase = \"/tmp/x.db\"\n";
  const std::string sim = "[[instrument]]\nname = \"sim\"\ndriver = \"simulated\"\npoll_interval_s = 5\n"
                          "[instrument.simulation]\nozone_du = 260\n";
  auto none = parse_daemon_config(toml::parse(base), "uvdosed.toml");
  ASSERT_TRUE(none) << none.message();
  EXPECT_EQ(none->sky.ozone_du, 300);
  // A simulated sky's ozone follows the seasons around its annual mean: the bound takes the year's
  // lowest (October's, 286/337 of the mean), or the fixed value.
  auto from_sim = parse_daemon_config(toml::parse(base + sim), "uvdosed.toml");
  ASSERT_TRUE(from_sim) << from_sim.message();
  EXPECT_NEAR(from_sim->sky.ozone_du, 260 * 286.0 / 337.0, 1.0);
  auto fixed = parse_daemon_config(toml::parse(base + sim + "seasonal_ozone = false\n"), "uvdosed.toml");
  ASSERT_TRUE(fixed) << fixed.message();
  EXPECT_EQ(fixed->sky.ozone_du, 260);
  // A cycle that would take the spring ozone past 700 DU (650 x 384/337) is refused, naming the key.
  std::string high = sim;
  high.replace(high.find("ozone_du = 260"), 14, "ozone_du = 650");
  auto refused = parse_daemon_config(toml::parse(base + high), "uvdosed.toml");
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.message().find("ozone_du: with seasonal_ozone"), std::string::npos) << refused.message();
  EXPECT_TRUE(parse_daemon_config(toml::parse(base + high + "seasonal_ozone = false\n"), "uvdosed.toml"));
  auto given = parse_daemon_config(toml::parse(base + "[sky]\nozone_du = 280\n" + sim), "uvdosed.toml");
  ASSERT_TRUE(given) << given.message();
  EXPECT_EQ(given->sky.ozone_du, 280);
  EXPECT_FALSE(parse_daemon_config(toml::parse(base + "[sky]\nozone_du = 50\n"), "uvdosed.toml"));
}

// The diffuse sky's model: isotropic unless [sky] model names another; a wrong name names the key.
TEST(DaemonConfigValidation, TheSkyModelIsIsotropicUnlessNamed) {
  const std::string base = "[station]\nlatitude_deg = 46.8\nlongitude_deg = 6.9\n[storage]\ndatabase = \"/tmp/x.db\"\n";
  auto none = parse_daemon_config(toml::parse(base), "uvdosed.toml");
  ASSERT_TRUE(none) << none.message();
  EXPECT_EQ(none->sky.model, sky::SkyModel::isotropic);
  auto named = parse_daemon_config(toml::parse(base + "[sky]\nmodel = \"brunger_hooper\"\n"), "uvdosed.toml");
  ASSERT_TRUE(named) << named.message();
  EXPECT_EQ(named->sky.model, sky::SkyModel::brunger_hooper);
  auto wrong = parse_daemon_config(toml::parse(base + "[sky]\nmodel = \"perez\"\n"), "uvdosed.toml");
  ASSERT_FALSE(wrong);
  EXPECT_NE(wrong.message().find("model"), std::string::npos) << wrong.message();
}

// [reports]: off unless a directory is named; a relative directory is the configuration file's;
// a misspelt key is an error like everywhere else.
TEST(DaemonConfigReports, TheDirectoryIsResolvedAndUnknownKeysRefused) {
  const std::string base = "[station]\nlatitude_deg = 46.8\nlongitude_deg = 6.9\n[storage]\ndatabase = \"/tmp/x.db\"\n";
  auto none = parse_daemon_config(toml::parse(base), "/etc/uvdose/uvdosed.toml");
  ASSERT_TRUE(none) << none.message();
  EXPECT_TRUE(none->reports.directory.empty());
  auto relative = parse_daemon_config(toml::parse(base + "[reports]\ndirectory = \"public\"\nday_plot = false\n"),
                                      "/etc/uvdose/uvdosed.toml");
  ASSERT_TRUE(relative) << relative.message();
  EXPECT_EQ(relative->reports.directory, "/etc/uvdose/public");
  EXPECT_FALSE(relative->reports.day_plot);
  auto typo = parse_daemon_config(toml::parse(base + "[reports]\ndirectry = \"/srv/www\"\n"), "uvdosed.toml");
  ASSERT_FALSE(typo);
  EXPECT_NE(typo.message().find("directry"), std::string::npos) << typo.message();
}

}  // namespace
}  // namespace uvdose::config
