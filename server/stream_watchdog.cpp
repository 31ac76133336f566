#include "server/stream_watchdog.h"

#include <spdlog/spdlog.h>

#include <algorithm>

namespace modalfold::server {
namespace {

/// The watchdog looks this many times per idle timeout (so a stall is cancelled between
/// 1 and 1.25 timeouts after its write began), and at least this often.
constexpr int kChecksPerTimeout = 4;
constexpr std::chrono::milliseconds kMinCheckInterval{10};

}  // namespace

StreamWatchdog::StreamWatchdog(std::chrono::milliseconds idle_timeout)
    : idle_timeout_(idle_timeout) {
  if (idle_timeout_.count() > 0) thread_ = std::thread([this] { run(); });
}

StreamWatchdog::~StreamWatchdog() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  stop_.notify_all();
  if (thread_.joinable()) thread_.join();
}

std::unique_ptr<StreamWatchdog::Watch> StreamWatchdog::watch(grpc::ServerContext& context) {
  std::lock_guard lock(mutex_);
  Entry entry;
  entry.context = &context;
  entries_.push_back(entry);
  return std::make_unique<Watch>(*this, std::prev(entries_.end()));
}

StreamWatchdog::Watch::Watch(StreamWatchdog& watchdog, std::list<Entry>::iterator entry)
    : watchdog_(watchdog), entry_(entry) {}

StreamWatchdog::Watch::~Watch() {
  std::lock_guard lock(watchdog_.mutex_);
  watchdog_.entries_.erase(entry_);
}

void StreamWatchdog::Watch::begin_write() {
  std::lock_guard lock(watchdog_.mutex_);
  entry_->writing = true;
  entry_->write_started = std::chrono::steady_clock::now();
}

void StreamWatchdog::Watch::end_write() {
  std::lock_guard lock(watchdog_.mutex_);
  entry_->writing = false;
}

bool StreamWatchdog::Watch::timed_out() const {
  std::lock_guard lock(watchdog_.mutex_);
  return entry_->timed_out;
}

void StreamWatchdog::run() {
  const auto interval = std::max(kMinCheckInterval, idle_timeout_ / kChecksPerTimeout);
  std::unique_lock lock(mutex_);
  while (!stop_.wait_for(lock, interval, [this] { return stopping_; })) {
    const auto now = std::chrono::steady_clock::now();
    for (Entry& entry : entries_) {
      if (entry.writing && !entry.timed_out && now - entry.write_started > idle_timeout_) {
        // Under the mutex: the Watch (and so the call's context) cannot go away meanwhile.
        entry.timed_out = true;
        entry.context->TryCancel();
        spdlog::warn("stream watchdog: a client did not read its stream for {} ms; call cancelled",
                     idle_timeout_.count());
      }
    }
  }
}

}  // namespace modalfold::server
