// Strict reading of one TOML table: typed keys with ranges and defaults, errors that name the
// file, line and dotted key, and every key not read reported as unknown (a typo must not pass).
#pragma once

#include <toml++/toml.h>

#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace uvdose::config {

struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class TableReader {
 public:
  // `path` is the dotted name of the table ("station", "alert[2]") used in messages.
  TableReader(const toml::table& table, std::string file, std::string path);

  double number(const char* key, double fallback, double lo, double hi);
  double required_number(const char* key, double lo, double hi);
  std::optional<double> optional_number(const char* key, double lo, double hi);
  long long integer(const char* key, long long fallback, long long lo, long long hi);
  bool boolean(const char* key, bool fallback);
  std::string string(const char* key, const std::string& fallback);
  std::string required_string(const char* key);
  // A string that must be one of `choices`.
  std::string choice(const char* key, const std::string& fallback, const std::vector<std::string>& choices);
  std::vector<std::string> strings(const char* key);
  const toml::table* table(const char* key);
  const toml::array* array(const char* key);
  bool has(const char* key) const { return table_.contains(key); }

  // Throws for the first key present in the table and never asked for.
  void finish() const;

  [[noreturn]] void fail(const char* key, const std::string& what) const;
  std::string where(const char* key) const;
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }

 private:
  const toml::node* get(const char* key);
  const toml::table& table_;
  std::string file_, path_;
  std::set<std::string> read_;
};

}  // namespace uvdose::config
