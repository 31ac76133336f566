#pragma once
// Helpers of the server tests that need neither gRPC nor core: temporary directories and
// polling. The runtime tests (worker pool, job runner, event queue, durable files) use only
// these, so they build without core for the ThreadSanitizer step of CI.

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

#include "support/time_scale.h"

namespace modalfold::server::testing {

/// A fresh directory under the system temp dir, removed with the object.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::filesystem::path& path() const { return path_; }
  std::string str() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

/// Polls `predicate` every 10 ms until it holds or `timeout` (scaled: support/time_scale.h)
/// passes; returns whether it held.
template <class Predicate>
bool eventually(Predicate predicate, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + modalfold::testing::scaled(timeout);
  while (std::chrono::steady_clock::now() < end) {
    if (predicate()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return predicate();
}

}  // namespace modalfold::server::testing
