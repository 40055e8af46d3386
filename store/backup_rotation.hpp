// Rotated backups for cron: `NAME.YYYYMMDDTHHMMSSZ.db` copies of the station database in one
// directory, the newest N kept. Only files of exactly that pattern (and SQLite's header) are ever
// deleted, and only after the new copy is complete, flushed and renamed into place.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "common/result.hpp"

namespace uvdose::store {

class Store;

// The NAME of a database's rotated copies: its file name without the last extension
// ("/var/lib/uvdose/uvdose.db" -> "uvdose").
std::string backup_stem(const std::string& database_path);

// "NAME.20261224T062400Z.db" for the UTC second `utc_s`.
std::string rotated_backup_name(std::string_view stem, std::int64_t utc_s);

// Whether `file_name` (no directory) is one of `stem`'s rotated copies: the stem, a dot, 8 digits,
// 'T', 6 digits, 'Z', ".db", nothing else (so "uvdose.db.partial" or "uvdose.keep.db" never are).
bool is_rotated_backup_name(std::string_view file_name, std::string_view stem);

struct RotationOutcome {
  std::string written;                 // the new copy's path
  std::vector<std::string> deleted;    // older copies removed, oldest first
  std::vector<std::string> warnings;   // copies left alone, and deletions that failed (path named)
};

// Writes `store`'s copy as `directory`/rotated_backup_name(stem, now_utc_s) (Store::backup_to:
// temporary name, fsync, rename), then deletes the oldest of the stem's copies beyond `keep`
// (>= 1). The copy just written is always kept, even when a clock that ran ahead left copies with
// later names. A file of the pattern that is not a regular file or lacks SQLite's header is left
// alone, not counted, and named in the warnings. Errors name the directory or file.
Result<RotationOutcome> backup_with_rotation(Store& store, const std::string& directory, int keep,
                                             std::int64_t now_utc_s);

}  // namespace uvdose::store
