#pragma once
/// Sessions' last use, cheap enough to write on every use: an append-only text file
/// (DIR/sessions/touch.log), one "<session id> <unix ms>\n" line per recorded use. A use is
/// appended when the session's last appended stamp is `interval` old or more (the store
/// passes TTL/10), so the file grows by at most one line per session per interval; when it
/// holds more than twice as many lines as sessions (plus a floor), it is rewritten with one
/// line per session (atomically).
///
/// Why not the session file: rewriting a session (its modes included) on every use costs
/// what the use costs. A line reaches the page cache with one write(2), which survives the
/// process being killed (kill -9, OOM); a power cut may lose what the kernel has not
/// written back yet. On restart the store counts a session's idle time from its last line
/// plus `interval` (the use that may have gone unrecorded), never from an older stamp, so a
/// session used within its TTL is not evicted by the restart.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "core/common/status.h"

namespace modalfold::server {

class TouchLog {
 public:
  /// Reads what the file holds (malformed lines, e.g. a torn last one, are skipped) and
  /// opens it for appending, creating it if needed.
  static StatusOr<std::unique_ptr<TouchLog>> open(std::filesystem::path path,
                                                  std::chrono::milliseconds interval);
  ~TouchLog();
  TouchLog(const TouchLog&) = delete;
  TouchLog& operator=(const TouchLog&) = delete;

  /// The newest stamp found in the file for each session id, as read by open().
  const std::map<std::string, std::int64_t>& recovered() const { return recovered_; }
  std::chrono::milliseconds interval() const { return interval_; }

  /// A use of `id` at `unix_ms`: appended unless one was appended less than interval ago.
  /// Errors are logged, not returned: a use must not fail because its stamp could not be
  /// written (the session file still holds an older one).
  void record(const std::string& id, std::int64_t unix_ms);
  /// Stops tracking `id` (deleted or evicted); its lines go at the next rewrite.
  void forget(const std::string& id);
  /// Lines appended since the file was last rewritten (for tests).
  int lines() const;

 private:
  TouchLog(std::filesystem::path path, std::chrono::milliseconds interval);
  Status reopen_locked();
  void rewrite_locked();

  const std::filesystem::path path_;
  const std::chrono::milliseconds interval_;
  std::map<std::string, std::int64_t> recovered_;
  mutable std::mutex mutex_;
  int fd_ = -1;
  int lines_ = 0;
  std::map<std::string, std::int64_t> appended_;  ///< newest stamp in the file per live id
};

}  // namespace modalfold::server
