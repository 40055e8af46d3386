// Rotated backups: the timestamped name, its strict pattern, and the pruning after a complete copy.
#include "store/backup_rotation.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "common/atomic_file.hpp"
#include "store/store.hpp"

namespace uvdose::store {
namespace {

namespace fs = std::filesystem;

bool all_digits(std::string_view s) {
  return std::all_of(s.begin(), s.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; });
}

// SQLite's 16-byte file header: a pattern-named file that is not a database is someone else's.
bool has_sqlite_header(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::array<char, 16> head{};
  if (!in.read(head.data(), head.size())) return false;
  return std::string_view(head.data(), head.size()) == std::string_view("SQLite format 3\0", 16);
}

}  // namespace

std::string backup_stem(const std::string& database_path) {
  const fs::path p(database_path);
  const std::string stem = p.stem().string();
  return stem.empty() ? p.filename().string() : stem;
}

std::string rotated_backup_name(std::string_view stem, std::int64_t utc_s) {
  using namespace std::chrono;
  const sys_seconds t{seconds{utc_s}};
  const auto day = floor<days>(t);
  const year_month_day ymd{day};
  const hh_mm_ss<seconds> hms{t - day};
  return fmt::format("{}.{:04}{:02}{:02}T{:02}{:02}{:02}Z.db", stem, static_cast<int>(ymd.year()),
                     static_cast<unsigned>(ymd.month()), static_cast<unsigned>(ymd.day()), hms.hours().count(),
                     hms.minutes().count(), hms.seconds().count());
}

bool is_rotated_backup_name(std::string_view name, std::string_view stem) {
  // stem + ".YYYYMMDDTHHMMSSZ.db": 1 + 8 + 1 + 6 + 1 + 3 characters after the stem.
  constexpr std::size_t tail = 20;
  if (stem.empty() || name.size() != stem.size() + tail || name.substr(0, stem.size()) != stem) return false;
  const std::string_view t = name.substr(stem.size());
  return t[0] == '.' && all_digits(t.substr(1, 8)) && t[9] == 'T' && all_digits(t.substr(10, 6)) && t[16] == 'Z' &&
         t.substr(17) == ".db";
}

Result<RotationOutcome> backup_with_rotation(Store& store, const std::string& directory, int keep,
                                             std::int64_t now_utc_s) {
  if (keep < 1) return make_error(fmt::format("backup --keep {}: keep at least 1 copy", keep));
  std::error_code ec;
  const fs::file_status st = fs::status(directory, ec);
  if (ec || !fs::exists(st)) return make_error("backup directory " + directory + " does not exist");
  if (!fs::is_directory(st)) return make_error("backup directory " + directory + " is not a directory");

  const std::string stem = backup_stem(store.path());
  RotationOutcome out;
  out.written = (fs::path(directory) / rotated_backup_name(stem, now_utc_s)).string();
  try {
    store.backup_to(out.written);  // complete, flushed and renamed before anything is deleted
  } catch (const SqliteError& e) {
    return make_error(e.what());
  }

  // The stem's other copies, newest name first; the one just written is never among the deleted.
  std::vector<fs::path> copies;
  for (fs::directory_iterator it(directory, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path p = it->path();
    const std::string name = p.filename().string();
    if (!is_rotated_backup_name(name, stem) || p == fs::path(out.written)) continue;
    std::error_code type_ec;
    if (!it->is_regular_file(type_ec) || it->is_symlink(type_ec)) {
      out.warnings.push_back(p.string() + ": named like a backup but not a regular file; left alone");
      continue;
    }
    if (!has_sqlite_header(p)) {
      out.warnings.push_back(p.string() + ": named like a backup but not an SQLite database; left alone");
      continue;
    }
    copies.push_back(p);
  }
  if (ec) {
    out.warnings.push_back("backup directory " + directory + ": cannot list it to rotate: " + ec.message());
    return out;
  }
  std::sort(copies.begin(), copies.end(), [](const fs::path& a, const fs::path& b) { return a.filename() > b.filename(); });
  const std::size_t others_kept = static_cast<std::size_t>(keep) - 1;
  for (std::size_t i = copies.size(); i > others_kept; --i) {  // oldest first
    const fs::path& old = copies[i - 1];
    std::error_code rm_ec;
    if (fs::remove(old, rm_ec))
      out.deleted.push_back(old.string());
    else
      out.warnings.push_back(old.string() + ": cannot delete: " + rm_ec.message());
  }
  if (!out.deleted.empty()) {
    if (auto s = fsync_path(directory); !s) out.warnings.push_back(s.message());
  }
  return out;
}

}  // namespace uvdose::store
