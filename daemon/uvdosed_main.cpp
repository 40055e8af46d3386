// `uvdosed`: the station daemon. The minute loop arrives with the daemon issue; this entry point
// already answers --version and --help.
#include <CLI/CLI.hpp>

#include <iostream>
#include <string>

#include "daemon/version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"uvdosed: real-time UV body dose daemon for a meteorological station"};
  app.set_version_flag("--version", std::string("uvdosed ") + uvdose::kVersion);
  std::string config_path = "/etc/uvdose/uvdosed.toml";
  app.add_option("--config", config_path, "configuration file (TOML)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  std::cerr << "uvdosed: the minute loop is not part of this build yet; see --help\n";
  return 1;
}
