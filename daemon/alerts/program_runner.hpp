// Runs a configured program for an alert: argv without a shell, the alert JSON on standard input
// and in environment variables, killed when it outlives its timeout.
#pragma once

#include <chrono>
#include <map>
#include <string>
#include <vector>

#include "common/result.hpp"

namespace uvdose::alerts {

struct ProgramOutcome {
  int exit_code = -1;      // -1 when killed by a signal
  bool timed_out = false;
};

Result<ProgramOutcome> run_program(const std::vector<std::string>& argv, const std::string& stdin_text,
                                   const std::map<std::string, std::string>& extra_env,
                                   std::chrono::milliseconds timeout);

}  // namespace uvdose::alerts
