// `uvdose backup --to FILE | --dir DIR --keep N [--config FILE | --database FILE]`: a consistent
// copy by VACUUM INTO, safe while the daemon writes (WAL readers see a committed snapshot); with
// --dir, timestamped copies for cron and the oldest beyond N deleted after the new one is whole.
#include <chrono>
#include <iostream>
#include <limits>

#include "station/daemon_config.hpp"

#include "cli/commands.hpp"
#include "common/number_option.hpp"
#include "store/backup_rotation.hpp"
#include "store/store.hpp"

namespace uvdose::cli {

void register_backup(CLI::App& app, Runner& run) {
  struct Options {
    std::string config, database, to, dir;
    int keep = 0;
  };
  auto opt = std::make_shared<Options>();
  auto* sub = app.add_subcommand("backup", "copy the station database consistently (VACUUM INTO)");
  auto* db = sub->add_option("--database", opt->database, "the uvdosed SQLite database");
  sub->add_option("--config", opt->config, "take storage.database from this uvdosed configuration")->excludes(db);
  auto* to = sub->add_option("--to", opt->to, "the backup file to create (must not exist)");
  auto* dir = sub->add_option("--dir", opt->dir,
                              "rotation (for cron): write NAME.YYYYMMDDTHHMMSSZ.db (UTC; NAME: the database's file "
                              "name without .db) into this existing directory")
                  ->excludes(to);
  sub->add_option("--keep", opt->keep,
                  "with --dir: keep the newest N copies of NAME.YYYYMMDDTHHMMSSZ.db, delete older ones after the "
                  "new copy is complete; other files are never touched (default: keep all)")
      ->needs(dir)
      ->check(finite_in(1, 1e6));
  sub->callback([&run, opt, to, dir] {
    run = [opt, to, dir] {
      if (to->count() == 0 && dir->count() == 0) {
        std::cerr << "uvdose backup: give --to FILE or --dir DIR\n";
        return 1;
      }
      if (!opt->config.empty()) {
        auto c = config::load_daemon_config(opt->config);
        if (!c) {
          std::cerr << "uvdose backup: " << c.message() << "\n";
          return 1;
        }
        opt->database = c->storage.database;
      }
      if (opt->database.empty()) {
        std::cerr << "uvdose backup: give --config or --database\n";
        return 1;
      }
      auto store = store::Store::attach(opt->database);
      if (!store) {
        std::cerr << "uvdose backup: " << store.message() << "\n";
        return 1;
      }
      if (!opt->dir.empty()) {
        const auto now_utc_s = std::chrono::duration_cast<std::chrono::seconds>(
                                   std::chrono::system_clock::now().time_since_epoch())
                                   .count();
        // No --keep: every copy stays (INT_MAX is "all" to the pruning).
        const int keep = opt->keep > 0 ? opt->keep : std::numeric_limits<int>::max();
        auto r = store::backup_with_rotation(*store, opt->dir, keep, now_utc_s);
        if (!r) {
          std::cerr << "uvdose backup: " << r.message() << "\n";
          return 1;
        }
        std::cout << "backup of " << opt->database << " written to " << r->written << "\n";
        for (const auto& d : r->deleted) std::cout << "deleted older backup " << d << "\n";
        for (const auto& w : r->warnings) std::cerr << "uvdose backup: " << w << "\n";
        return r->warnings.empty() ? 0 : 1;  // cron mails a copy that was kept against --keep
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
