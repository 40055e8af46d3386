// `uvdose backup --to FILE [--config FILE | --database FILE]`: a consistent copy by VACUUM INTO,
// safe while the daemon writes (WAL readers see a committed snapshot).
#include <iostream>

#include "daemon/cli/commands.hpp"
#include "daemon/store/store.hpp"

namespace uvdose::cli {

void register_backup(CLI::App& app, Runner& run) {
  struct Options {
    std::string database, to;
  };
  auto opt = std::make_shared<Options>();
  auto* sub = app.add_subcommand("backup", "copy the station database consistently (VACUUM INTO)");
  sub->add_option("--database", opt->database, "the uvdosed SQLite database")->required();
  sub->add_option("--to", opt->to, "the backup file to create (must not exist)")->required();
  sub->callback([&run, opt] {
    run = [opt] {
      auto store = store::Store::attach(opt->database);
      if (!store) {
        std::cerr << "uvdose backup: " << store.message() << "\n";
        return 1;
      }
      try {
        store->backup_to(opt->to);
      } catch (const store::SqliteError& e) {
        std::cerr << "uvdose backup: " << e.what() << "\n";
        return 1;
      }
      std::cout << "backup of " << opt->database << " written to " << opt->to << "\n";
      return 0;
    };
  });
}

}  // namespace uvdose::cli
