// The local runner: fork and exec of run-shard children, at most `jobs` at once, reaped with waitpid.
#include "campaign/local_runner.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <optional>
#include <cerrno>
#include <cstring>
#include <map>

#include "campaign/eta.hpp"
#include "campaign/shard_state.hpp"

namespace uvdose::campaign {
namespace {

// A child running one shard, its stdout and stderr in `log`.
pid_t start_shard(const std::string& program, const std::string& manifest, int index, const std::string& log) {
  const pid_t pid = ::fork();
  if (pid != 0) return pid;  // the parent (or -1)
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd >= 0) {
    ::dup2(fd, STDOUT_FILENO);
    ::dup2(fd, STDERR_FILENO);
  }
  const std::string index_text = std::to_string(index);
  ::setenv("UVDOSE_CAMPAIGN_RUNNER", "local", 1);
  ::execl(program.c_str(), program.c_str(), "campaign", "run-shard", manifest.c_str(), index_text.c_str(), "--no-progress",
          static_cast<char*>(nullptr));
  const std::string why = fmt::format("cannot run {}: {}\n", program, std::strerror(errno));
  [[maybe_unused]] auto n = ::write(STDERR_FILENO, why.data(), why.size());
  ::_exit(127);
}

// The bar counts whole shards; the ETA (once a shard of this run finished) says how long is left.
void draw(std::ostream& err, std::size_t finished, std::size_t total, int running, int failed,
          const std::optional<double>& eta_s) {
  const int width = 40;
  const int bar = total == 0 ? width : static_cast<int>(finished * width / total);
  err << '\r' << '[' << std::string(bar, '=') << std::string(width - bar, ' ') << "] "
      << fmt::format("{}/{} shards, {} running, {} failed", finished, total, running, failed)
      << (eta_s && finished < total ? ", ETA " + format_duration(*eta_s) + "   " : std::string("   ")) << std::flush;
}

}  // namespace

LocalRunSummary run_local(const Manifest& m, int jobs, const std::string& program, bool progress, std::ostream& out,
                          std::ostream& err) {
  LocalRunSummary summary;
  std::vector<int> to_run;
  for (const Shard& s : m.shards) {
    if (shard_status(m, s).state == ShardState::done) ++summary.skipped;
    else to_run.push_back(s.index);
  }
  const std::size_t total = m.shards.size();
  std::map<pid_t, int> running;  // pid -> shard index
  std::map<pid_t, std::chrono::steady_clock::time_point> started;
  std::size_t timed = 0;  // shards of this run that finished, and their wall seconds
  double timed_seconds = 0;
  std::size_t next = 0;
  auto finished = [&] { return static_cast<std::size_t>(summary.skipped + summary.ran + summary.failed); };
  auto eta = [&] { return eta_seconds(total - finished(), timed, timed_seconds, std::max(1, jobs)); };
  if (progress) draw(err, finished(), total, 0, 0, std::nullopt);
  while (next < to_run.size() || !running.empty()) {
    while (next < to_run.size() && static_cast<int>(running.size()) < std::max(1, jobs)) {
      const int index = to_run[next++];
      const std::string log = fmt::format("{}/logs/local_{}.out", m.output_dir, index);
      const pid_t pid = start_shard(program, m.path, index, log);
      if (pid < 0) {
        err << fmt::format("\nuvdose campaign run: shard {}: cannot start a process: {}\n", index, std::strerror(errno));
        ++summary.failed;
        continue;
      }
      running[pid] = index;
      started[pid] = std::chrono::steady_clock::now();
    }
    if (running.empty()) break;
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      break;
    }
    auto it = running.find(pid);
    if (it == running.end()) continue;
    const int index = it->second;
    running.erase(it);
    const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started[pid]).count();
    started.erase(pid);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
      ++summary.ran;
      timed_seconds += took_s;  // a failure's time says nothing of a shard's (it may fail at once)
      ++timed;
    } else {
      ++summary.failed;
      const std::string how = WIFSIGNALED(status) ? fmt::format("killed by signal {}", WTERMSIG(status))
                                                  : fmt::format("exit code {}", WEXITSTATUS(status));
      if (progress) err << '\n';
      err << fmt::format("uvdose campaign run: shard {} ({}) failed ({}); see {}/logs/local_{}.out\n", index,
                         m.shards[static_cast<std::size_t>(index)].id, how, m.output_dir, index);
    }
    if (progress) draw(err, finished(), total, static_cast<int>(running.size()), summary.failed, eta());
  }
  if (progress) err << '\n';
  out << fmt::format("{} shards: {} run, {} done before, {} failed\n", total, summary.ran, summary.skipped, summary.failed);
  return summary;
}

}  // namespace uvdose::campaign
