// The spill journal's file format (JSON lines), its durable append (write, fsync, cut back on
// failure) and its import into the database in order, resumable after any interruption.
#include "store/minute_journal.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <ctime>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "common/parse_error.hpp"

namespace uvdose::store {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json opt(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

// The reading side takes nothing on trust (a journal is a file anyone may have edited): each field
// is of its JSON type and, for integers, in the range its C++ type and the times allow. nlohmann's
// get<int64_t>() of 1e308 would convert a double out of range (undefined behaviour), and a time
// of 1e18 s would overflow in its milliseconds.
constexpr std::int64_t kFirstUtcS = -62135596800;  // 0001-01-01T00:00:00Z
constexpr std::int64_t kLastUtcS = 253402300799;   // 9999-12-31T23:59:59Z

const json& field(const json& j, const char* key) {
  if (!j.is_object()) throw ParseError(std::string("expected an object holding '") + key + "'");
  return j.at(key);
}

std::int64_t integer_of(const json& j, const char* key, std::int64_t lo, std::int64_t hi) {
  const json& v = field(j, key);
  if (!v.is_number_integer()) throw ParseError(std::string(key) + ": expected an integer");
  const bool inside = v.is_number_unsigned() ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(hi)  // hi >= 0 here
                                             : v.get<std::int64_t>() >= lo && v.get<std::int64_t>() <= hi;
  if (!inside)
    throw ParseError(std::string(key) + ": " + v.dump() + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v.get<std::int64_t>();
}

double number_of(const json& j, const char* key) {
  const json& v = field(j, key);
  if (!v.is_number()) throw ParseError(std::string(key) + ": expected a number");
  return v.get<double>();
}

std::optional<double> optional_number_of(const json& j, const char* key) {
  if (field(j, key).is_null()) return std::nullopt;
  return number_of(j, key);
}

// A field newer than some journals (the ambient of a dose row, written from schema 5 on): a
// journal spilled by an older uvdosed lacks it, and its minutes are imported all the same.
std::optional<double> newer_number_of(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key)) return std::nullopt;
  return optional_number_of(j, key);
}

std::string string_of(const json& j, const char* key) {
  const json& v = field(j, key);
  if (!v.is_string()) throw ParseError(std::string(key) + ": expected a string");
  return v.get<std::string>();
}

const json& array_of(const json& j, const char* key) {
  const json& v = field(j, key);
  if (!v.is_array()) throw ParseError(std::string(key) + ": expected an array");
  return v;
}

json minute_json(const MinuteRow& m) {
  return json{{"t", m.minute_utc_s},         {"status", to_string(m.status)}, {"g", opt(m.global_wm2)},
              {"d", opt(m.diffuse_wm2)},     {"n", opt(m.direct_normal_wm2)}, {"r", opt(m.reflected_wm2)},
              {"uvi", opt(m.uvi)},           {"eb", m.e_b_wm2},              {"ed", m.e_d_wm2},
              {"er", m.e_r_wm2},             {"eg", m.e_g_wm2},              {"flags", m.flags},
              {"samples", m.sample_count},   {"zen", m.zenith_deg},          {"az", m.azimuth_deg},
              {"el", m.elevation_deg}};
}

MinuteRow minute_of(const json& j) {
  MinuteRow m;
  m.minute_utc_s = integer_of(j, "t", kFirstUtcS, kLastUtcS);
  auto status = parse_minute_status(string_of(j, "status"));
  if (!status) throw ParseError("status: unknown minute status");
  m.status = *status;
  m.global_wm2 = optional_number_of(j, "g");
  m.diffuse_wm2 = optional_number_of(j, "d");
  m.direct_normal_wm2 = optional_number_of(j, "n");
  m.reflected_wm2 = optional_number_of(j, "r");
  m.uvi = optional_number_of(j, "uvi");
  m.e_b_wm2 = number_of(j, "eb");
  m.e_d_wm2 = number_of(j, "ed");
  m.e_r_wm2 = number_of(j, "er");
  m.e_g_wm2 = number_of(j, "eg");
  m.flags = static_cast<std::uint32_t>(integer_of(j, "flags", 0, UINT32_MAX));
  m.sample_count = static_cast<int>(integer_of(j, "samples", 0, INT32_MAX));
  m.zenith_deg = number_of(j, "zen");
  m.azimuth_deg = number_of(j, "az");
  m.elevation_deg = number_of(j, "el");
  return m;
}

std::string hex_of(const std::vector<std::byte>& blob) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string out(blob.size() * 2, '0');
  for (std::size_t i = 0; i < blob.size(); ++i) {
    const auto b = static_cast<unsigned>(blob[i]);
    out[2 * i] = kDigits[b >> 4];
    out[2 * i + 1] = kDigits[b & 15];
  }
  return out;
}

std::vector<std::byte> blob_of(const std::string& hex) {
  if (hex.size() % 2) throw ParseError("state blob of odd length");
  auto nibble = [](char c) -> unsigned {
    if (c >= '0' && c <= '9') return static_cast<unsigned>(c - '0');
    if (c >= 'a' && c <= 'f') return static_cast<unsigned>(c - 'a' + 10);
    throw ParseError("state blob is not hex");
  };
  std::vector<std::byte> out(hex.size() / 2);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = static_cast<std::byte>(nibble(hex[2 * i]) << 4 | nibble(hex[2 * i + 1]));
  return out;
}

Status fsync_directory(const fs::path& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return make_error("journal directory " + dir.string() + ": " + std::strerror(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) return make_error("journal directory " + dir.string() + ": fsync: " + std::strerror(err));
  return Ok{};
}

}  // namespace

std::vector<std::string> journal_locations(const std::string& database, const std::string& spill_dir) {
  std::vector<std::string> out{database + ".journal"};
  if (!spill_dir.empty()) out.push_back((fs::path(spill_dir) / (fs::path(database).filename().string() + ".journal")).string());
  return out;
}

std::string encode_journal_record(const MinuteCommit& c) {
  json replaced = json::array(), raw = json::array(), doses = json::array(), states = json::array();
  for (const auto& r : c.replaced) replaced.push_back(minute_json(r));
  for (const auto& r : c.raw)
    raw.push_back(json{{"t", r.time_ms}, {"i", r.instrument}, {"c", r.channel}, {"role", r.role}, {"unit", r.unit},
                       {"status", r.status}, {"detail", r.detail}, {"v", opt(r.value)}, {"temp", opt(r.temperature_c)}});
  for (const auto& d : c.doses)
    doses.push_back(json{{"p", d.profile}, {"z", d.zone}, {"day", d.local_day}, {"dir", d.direct_jm2}, {"dif", d.diffuse_jm2},
                         {"ref", d.reflected_jm2}, {"tot", d.total_jm2}, {"max", d.max_total_jm2}, {"tz", d.timezone},
                         {"aout", opt(d.ambient_outdoor_jm2)}, {"aday", opt(d.ambient_day_jm2)},
                         {"u", opt(d.u_jm2)}, {"U95", opt(d.U95_jm2)}});
  for (const auto& s : c.states)
    states.push_back(json{{"p", s.profile}, {"day", s.local_day}, {"t", s.last_minute_utc_s}, {"blob", hex_of(s.blob)}, {"tz", s.timezone}});
  const json record{{"minute", minute_json(c.minute)}, {"replaced", replaced}, {"raw", raw}, {"doses", doses}, {"states", states}};
  // Instrument details are outside text: invalid UTF-8 is replaced rather than thrown on.
  return record.dump(-1, ' ', false, json::error_handler_t::replace);
}

Result<MinuteCommit> decode_journal_record(const std::string& line) {
  try {
    const json j = json::parse(line);
    MinuteCommit c;
    c.minute = minute_of(field(j, "minute"));
    for (const auto& r : array_of(j, "replaced")) c.replaced.push_back(minute_of(r));
    for (const auto& r : array_of(j, "raw"))
      c.raw.push_back(RawSampleRow{integer_of(r, "t", kFirstUtcS * 1000, kLastUtcS * 1000 + 999), string_of(r, "i"),
                                   string_of(r, "c"), string_of(r, "role"), string_of(r, "unit"), string_of(r, "status"),
                                   string_of(r, "detail"), optional_number_of(r, "v"), optional_number_of(r, "temp")});
    for (const auto& d : array_of(j, "doses"))
      c.doses.push_back(DoseRow{string_of(d, "p"), string_of(d, "z"), string_of(d, "day"), number_of(d, "dir"),
                                number_of(d, "dif"), number_of(d, "ref"), number_of(d, "tot"), number_of(d, "max"),
                                string_of(d, "tz"), newer_number_of(d, "aout"), newer_number_of(d, "aday"),
                                newer_number_of(d, "u"), newer_number_of(d, "U95")});
    for (const auto& s : array_of(j, "states"))
      c.states.push_back(StateRow{string_of(s, "p"), string_of(s, "day"), integer_of(s, "t", kFirstUtcS, kLastUtcS),
                                  blob_of(string_of(s, "blob")), string_of(s, "tz")});
    return c;
  } catch (const nlohmann::json::exception& e) {  // not JSON, a key missing, a value of another type
    return make_error(e.what());
  } catch (const ParseError& e) {
    return make_error(e.what());
  }
}

Status append_journal(const std::string& path, const std::vector<const MinuteCommit*>& records) {
  const bool existed = fs::exists(path);
  if (!existed) {
    std::error_code ec;
    fs::create_directories(fs::path(path).parent_path(), ec);
  }
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0640);
  if (fd < 0) return make_error("journal " + path + ": cannot open: " + std::strerror(errno));
  const off_t before = ::lseek(fd, 0, SEEK_END);
  std::string text;
  for (const MinuteCommit* r : records) text += encode_journal_record(*r) + "\n";
  std::size_t done = 0;
  int err = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      err = errno;
      break;
    }
    done += static_cast<std::size_t>(n);
  }
  if (err == 0 && ::fsync(fd) != 0) err = errno;
  if (err != 0) {
    // No half record may stay: the next append would follow a line nobody can read.
    if (before >= 0 && ::ftruncate(fd, before) == 0) (void)::fsync(fd);
    ::close(fd);
    if (!existed && before == 0) ::unlink(path.c_str());
    return make_error("journal " + path + ": " + std::strerror(err));
  }
  ::close(fd);
  if (!existed) {
    if (auto s = fsync_directory(fs::path(path).parent_path()); !s) return s;
  }
  return Ok{};
}

JournalImport import_journal(const std::string& path, const std::function<void(const MinuteCommit&)>& write,
                             const JournalCheck& check) {
  JournalImport out;
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (!fs::exists(status)) {
    out.complete = true;
    return out;
  }
  if (!fs::is_regular_file(status)) {
    out.database_error = "journal " + path + " is not a regular file";
    return out;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    out.database_error = "journal " + path + ": cannot be read";
    return out;
  }
  std::string line;
  int line_no = 0;
  std::string rejects;  // the lines of the .rejected file
  const auto reject = [&](const std::string& why) {
    out.bad_lines.push_back(path + ":" + std::to_string(line_no) + ": " + why);
    rejects += json{{"line", line_no}, {"reason", why}, {"record", line}}.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
  };
  while (std::getline(in, line)) {
    ++line_no;
    if (in.eof()) {
      // No newline: the append of this record never finished (and was never acknowledged).
      out.torn_tail = true;
      break;
    }
    auto record = decode_journal_record(line);
    if (!record) {
      reject(record.message());
      continue;
    }
    if (check) {
      if (auto verdict = check(*record); !verdict) {
        reject(verdict.message());
        continue;
      }
    }
    try {
      write(*record);
      ++out.imported;
    } catch (const SqliteError& e) {
      if (!e.is_transient_write_failure() && (e.code() & 0xff) == SQLITE_CONSTRAINT) {
        ++out.already_stored;
        continue;
      }
      out.database_error = e.what();
      return out;
    }
  }
  in.close();
  if (!rejects.empty()) {
    // Kept before the journal goes: a refused record is never only in a log line.
    out.rejected_file = path + ".rejected-" + std::to_string(::time(nullptr));
    const int fd = ::open(out.rejected_file.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0640);
    bool kept = fd >= 0;
    for (std::size_t done = 0; kept && done < rejects.size();) {
      const ssize_t n = ::write(fd, rejects.data() + done, rejects.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) kept = false;
      else done += static_cast<std::size_t>(n);
    }
    kept = kept && ::fsync(fd) == 0;
    const int err = errno;
    if (fd >= 0) ::close(fd);
    if (!kept) {
      out.database_error = "journal " + path + ": cannot keep its refused records in " + out.rejected_file + ": " + std::strerror(err);
      return out;
    }
  }
  fs::remove(path, ec);
  if (ec) {
    out.database_error = "journal " + path + ": " + ec.message();
    return out;
  }
  (void)fsync_directory(fs::path(path).parent_path());
  out.complete = true;
  return out;
}

std::optional<std::int64_t> journal_last_minute_utc_s(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::optional<std::int64_t> last;
  std::string line;
  while (std::getline(in, line)) {
    if (in.eof()) break;  // a torn last record
    if (auto r = decode_journal_record(line)) last = std::max(last.value_or(r->minute.minute_utc_s), r->minute.minute_utc_s);
  }
  return last;
}

std::size_t journal_record_count(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::size_t n = 0;
  std::string line;
  while (std::getline(in, line))
    if (!in.eof()) ++n;
  return n;
}

}  // namespace uvdose::store
