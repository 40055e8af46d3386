// One daemon per database: an exclusive flock on "<database>.lock", held for the process's life.
#pragma once

#include <string>

#include "common/result.hpp"

namespace uvdose::process {

class InstanceLock {
 public:
  // Fails with a message naming the lock file when another process holds it.
  static Result<InstanceLock> acquire(const std::string& database_path);
  InstanceLock(InstanceLock&& other) noexcept : fd_(other.fd_), path_(std::move(other.path_)) { other.fd_ = -1; }
  InstanceLock& operator=(InstanceLock&&) = delete;
  ~InstanceLock();

 private:
  InstanceLock(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  int fd_;
  std::string path_;
};

}  // namespace uvdose::process
