// Status: the shard states of shard_state.hpp, with Slurm's view added when scontrol answers.
#include "campaign/status.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <limits>
#include <memory>
#include <sstream>

#include "campaign/eta.hpp"
#include "campaign/shard_state.hpp"
#include "campaign/slurm_script.hpp"
#include "common/parse_number.hpp"

namespace uvdose::campaign {
namespace {

// "3-9%2" or "1,4,6-8" or "5": the indices it names.
std::vector<int> task_ids(std::string text) {
  if (auto pct = text.find('%'); pct != std::string::npos) text.resize(pct);
  std::vector<int> ids;
  std::istringstream parts(text);
  for (std::string part; std::getline(parts, part, ',');) {
    // A field scontrol does not write is ignored: the files still say the state.
    constexpr long long kMaxIndex = std::numeric_limits<int>::max();
    std::string_view range = part;
    Result<long long> step = 1;  // "1-9:2": every second index
    if (const auto colon = range.find(':'); colon != std::string_view::npos) {
      step = parse_integer(range.substr(colon + 1), 1, kMaxIndex);
      range = range.substr(0, colon);
    }
    const auto dash = range.find('-');
    const auto lo = parse_integer(range.substr(0, dash), 0, kMaxIndex);
    const auto hi = dash == std::string_view::npos ? lo : parse_integer(range.substr(dash + 1), 0, kMaxIndex);
    if (!lo || !hi || !step) continue;
    for (long long i = *lo; i <= *hi && (i - *lo) / *step < 1000000; i += *step) ids.push_back(static_cast<int>(i));
  }
  return ids;
}

// The output of a command, or nothing when it cannot run.
std::optional<std::string> command_output(const std::string& command) {
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen(command.c_str(), "r"), ::pclose);
  if (!pipe) return std::nullopt;
  std::string text;
  std::array<char, 4096> buf;
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), pipe.get())) text.append(buf.data(), n);
  if (::pclose(pipe.release()) != 0) return std::nullopt;
  return text;
}

}  // namespace

std::map<int, std::string> parse_scontrol_jobs(const std::string& text, const std::string& job_name) {
  std::map<int, std::pair<long long, std::string>> latest;  // index -> (job id, state)
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    std::map<std::string, std::string> fields;
    std::istringstream words(line);
    for (std::string w; words >> w;)
      if (auto eq = w.find('='); eq != std::string::npos) fields.emplace(w.substr(0, eq), w.substr(eq + 1));
    if (fields["JobName"] != job_name || !fields.count("ArrayTaskId")) continue;
    std::string state = fields["JobState"];
    if (state != "RUNNING" && state != "PENDING" && state != "COMPLETED" && fields.count("ExitCode"))
      state += " (exit " + fields["ExitCode"] + (fields["Reason"].empty() || fields["Reason"] == "None" ? "" : ", " + fields["Reason"]) + ")";
    // A task of a resubmitted array: the state of the latest job (the highest job id) counts.
    const auto parsed_job_id = parse_integer(fields["JobId"], 0, std::numeric_limits<long long>::max());
    const long long job_id = parsed_job_id ? *parsed_job_id : 0;  // none written: the oldest
    for (int id : task_ids(fields["ArrayTaskId"])) {
      auto [it, added] = latest.try_emplace(id, job_id, state);
      if (!added && job_id >= it->second.first) it->second = {job_id, state};
    }
  }
  std::map<int, std::string> states;
  for (const auto& [id, js] : latest) states[id] = js.second;
  return states;
}

int campaign_status(const Manifest& m, bool use_slurm, std::ostream& out) {
  std::map<int, std::string> slurm;
  bool slurm_answered = false;
  if (use_slurm)
    if (auto text = command_output("scontrol -o show job 2>/dev/null")) {
      slurm = parse_scontrol_jobs(*text, slurm_job_name(m));
      slurm_answered = true;
    }
  std::map<ShardState, int> counts;
  std::string lines;
  double done_seconds = 0;
  for (const Shard& s : m.shards) {
    ShardStatus st = shard_status(m, s);
    const auto task = slurm.find(s.index);
    // Slurm knows of tasks that have not reached their files yet (pending, or starting).
    if (st.state != ShardState::done && task != slurm.end() && (task->second == "RUNNING" || task->second == "PENDING")) {
      st.state = ShardState::running;
      st.detail = "Slurm: " + task->second;
    }
    ++counts[st.state];
    if (st.state == ShardState::done) {
      done_seconds += st.seconds;
      continue;
    }
    std::string detail = st.detail;
    if (task != slurm.end() && st.state != ShardState::running) detail += (detail.empty() ? "" : "; ") + ("Slurm: " + task->second);
    lines += fmt::format("  {:>5} {:<40} {:<11} {}\n", s.index, s.id, to_string(st.state), detail);
  }
  out << fmt::format("campaign {}: {} shards: ", m.campaign_name, m.shards.size());
  bool first = true;
  for (ShardState s : {ShardState::done, ShardState::running, ShardState::failed, ShardState::interrupted, ShardState::stale,
                       ShardState::pending}) {
    out << (first ? "" : ", ") << counts[s] << ' ' << to_string(s);
    first = false;
  }
  out << fmt::format("{}\n", use_slurm ? (slurm_answered ? " (with Slurm's job states)" : " (Slurm not reachable: files only)") : "");
  if (counts[ShardState::done] > 0)
    out << fmt::format("  done shards took {:.1f} s in all, {:.1f} s each on average\n", done_seconds,
                       done_seconds / counts[ShardState::done]);
  // The ETA from the done shards' mean, at as many at once as are running now (one when none is).
  const std::size_t left = m.shards.size() - static_cast<std::size_t>(counts[ShardState::done]);
  if (left > 0)
    if (const auto eta = eta_seconds(left, static_cast<std::size_t>(counts[ShardState::done]), done_seconds,
                                     counts[ShardState::running])) {
      const int at_once = std::max(1, counts[ShardState::running]);
      out << fmt::format("  ETA about {} for the {} shard(s) left, {} at once (from the done shards' mean)\n",
                         format_duration(*eta), left, at_once);
    }
  out << lines;
  return counts[ShardState::done] == static_cast<int>(m.shards.size()) ? 0 : 3;
}

}  // namespace uvdose::campaign
