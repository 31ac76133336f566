#include "server/touch_log.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <sstream>

#include "server/durable_file.h"
#include "server/ids.h"

namespace modalfold::server {
namespace {

/// Lines tolerated beyond twice the live sessions before a rewrite: a small store is not
/// rewritten every few uses.
constexpr int kRewriteSlackLines = 1024;

}  // namespace

TouchLog::TouchLog(std::filesystem::path path, std::chrono::milliseconds interval)
    : path_(std::move(path)), interval_(interval) {}

TouchLog::~TouchLog() {
  if (fd_ >= 0) ::close(fd_);
}

StatusOr<std::unique_ptr<TouchLog>> TouchLog::open(std::filesystem::path path,
                                                   std::chrono::milliseconds interval) {
  std::unique_ptr<TouchLog> log(new TouchLog(std::move(path), interval));
  if (std::filesystem::exists(log->path_)) {
    auto text = read_whole_file(log->path_);
    if (!text.ok()) return text.status();
    std::istringstream lines(*text);
    std::string id, stamp;
    for (std::string line; std::getline(lines, line);) {
      std::istringstream fields(line);
      std::int64_t ms = 0;
      if (!(fields >> id >> stamp) || !is_valid_id(id)) continue;
      const auto [end, error] = std::from_chars(stamp.data(), stamp.data() + stamp.size(), ms);
      if (error != std::errc() || end != stamp.data() + stamp.size() || ms <= 0) continue;
      std::int64_t& newest = log->recovered_[id];
      newest = std::max(newest, ms);
      ++log->lines_;
    }
    log->appended_ = log->recovered_;
  }
  std::lock_guard lock(log->mutex_);
  if (Status opened = log->reopen_locked(); !opened.ok()) {
    if (opened.code() != StatusCode::kFailedPrecondition) return opened;
    // A read-only data dir: the stored sessions are still served; their uses go unrecorded.
    spdlog::error("session store: {}; uses of sessions are not recorded", opened.message());
  }
  return log;
}

Status TouchLog::reopen_locked() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0600);
  if (fd_ < 0) return io_error("open", path_, errno);
  return {};
}

void TouchLog::record(const std::string& id, std::int64_t unix_ms) {
  std::lock_guard lock(mutex_);
  const auto it = appended_.find(id);
  if (it != appended_.end() && unix_ms - it->second < interval_.count()) return;
  const std::string line = fmt::format("{} {}\n", id, unix_ms);
  // One write(2) of a short line to an O_APPEND file: whole or (torn by a crash) skipped.
  if (fd_ < 0) return;  // not writable since open(), which logged it
  if (::write(fd_, line.data(), line.size()) != static_cast<ssize_t>(line.size())) {
    spdlog::error("session store: cannot append to {}: {}", path_.string(), std::strerror(errno));
    return;
  }
  appended_[id] = unix_ms;
  if (++lines_ > 2 * static_cast<int>(appended_.size()) + kRewriteSlackLines) rewrite_locked();
}

void TouchLog::forget(const std::string& id) {
  std::lock_guard lock(mutex_);
  appended_.erase(id);
}

int TouchLog::lines() const {
  std::lock_guard lock(mutex_);
  return lines_;
}

void TouchLog::rewrite_locked() {
  std::string text;
  for (const auto& [id, ms] : appended_) text += fmt::format("{} {}\n", id, ms);
  if (Status status = write_file_atomically(path_, text); !status.ok()) {
    spdlog::error("session store: cannot rewrite {}: {}", path_.string(), status.to_string());
    return;  // keep appending to the old file
  }
  lines_ = static_cast<int>(appended_.size());
  if (Status status = reopen_locked(); !status.ok()) {
    spdlog::error("session store: {}", status.to_string());
  }
}

}  // namespace modalfold::server
