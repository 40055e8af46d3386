// TableReader: typed, range-checked access to TOML keys with precise error locations.
#include "daemon/config/toml_reader.hpp"

#include <sstream>

namespace uvdose::config {

TableReader::TableReader(const toml::table& table, std::string file, std::string path)
    : table_(table), file_(std::move(file)), path_(std::move(path)) {}

std::string TableReader::where(const char* key) const {
  std::ostringstream s;
  const toml::node* n = table_.get(key);
  const auto line = n ? n->source().begin.line : table_.source().begin.line;
  s << file_ << ":" << line << ": " << (path_.empty() ? "" : path_ + ".") << key;
  return s.str();
}

void TableReader::fail(const char* key, const std::string& what) const { throw ConfigError(where(key) + ": " + what); }

const toml::node* TableReader::get(const char* key) {
  read_.insert(key);
  return table_.get(key);
}

double TableReader::number(const char* key, double fallback, double lo, double hi) {
  auto v = optional_number(key, lo, hi);
  return v ? *v : fallback;
}

std::optional<double> TableReader::optional_number(const char* key, double lo, double hi) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  auto v = n->value<double>();
  if (!v) fail(key, "expected a number");
  if (!(*v >= lo && *v <= hi)) {
    std::ostringstream s;
    s << *v << " is outside [" << lo << ", " << hi << "]";
    fail(key, s.str());
  }
  return *v;
}

double TableReader::required_number(const char* key, double lo, double hi) {
  auto v = optional_number(key, lo, hi);
  if (!v) throw ConfigError(file_ + ":" + std::to_string(table_.source().begin.line) + ": [" + path_ +
                            "] is missing required key '" + key + "'");
  return *v;
}

long long TableReader::integer(const char* key, long long fallback, long long lo, long long hi) {
  const toml::node* n = get(key);
  if (!n) return fallback;
  auto v = n->value_exact<int64_t>();
  if (!v) fail(key, "expected an integer");
  if (*v < lo || *v > hi) fail(key, std::to_string(*v) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return *v;
}

bool TableReader::boolean(const char* key, bool fallback) {
  const toml::node* n = get(key);
  if (!n) return fallback;
  auto v = n->value_exact<bool>();
  if (!v) fail(key, "expected true or false");
  return *v;
}

std::string TableReader::string(const char* key, const std::string& fallback) {
  const toml::node* n = get(key);
  if (!n) return fallback;
  auto v = n->value_exact<std::string>();
  if (!v) fail(key, "expected a string");
  return *v;
}

std::string TableReader::required_string(const char* key) {
  if (!table_.contains(key))
    throw ConfigError(file_ + ":" + std::to_string(table_.source().begin.line) + ": [" + path_ +
                      "] is missing required key '" + key + "'");
  return string(key, "");
}

std::string TableReader::choice(const char* key, const std::string& fallback, const std::vector<std::string>& choices) {
  std::string v = string(key, fallback);
  for (const auto& c : choices)
    if (c == v) return v;
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
  fail(key, "'" + v + "' is not one of " + list);
}

std::vector<std::string> TableReader::strings(const char* key) {
  const toml::node* n = get(key);
  if (!n) return {};
  const toml::array* a = n->as_array();
  if (!a) fail(key, "expected an array of strings");
  std::vector<std::string> out;
  for (const auto& e : *a) {
    auto v = e.value_exact<std::string>();
    if (!v) fail(key, "expected an array of strings");
    out.push_back(*v);
  }
  return out;
}

const toml::table* TableReader::table(const char* key) {
  const toml::node* n = get(key);
  if (!n) return nullptr;
  if (!n->is_table()) fail(key, "expected a table");
  return n->as_table();
}

const toml::array* TableReader::array(const char* key) {
  const toml::node* n = get(key);
  if (!n) return nullptr;
  if (!n->is_array()) fail(key, "expected an array");
  return n->as_array();
}

void TableReader::finish() const {
  for (auto&& [key, node] : table_) {
    std::string k(key.str());
    if (!read_.contains(k)) {
      std::ostringstream s;
      s << file_ << ":" << node.source().begin.line << ": " << (path_.empty() ? "" : path_ + ".") << k
        << ": unknown key";
      throw ConfigError(s.str());
    }
  }
}

}  // namespace uvdose::config
