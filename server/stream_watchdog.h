#pragma once
/// Cancels server streams whose client stopped reading (--stream-idle-timeout). A handler's
/// blocking Write cannot time out by itself (flow control holds it while the client's window
/// is full), so one thread watches every registered stream and TryCancel()s the call whose
/// write has been pending longer than the timeout: the Write then fails, the handler
/// abandons its EventQueue and the computation behind it stops, freeing its worker.

#include <grpcpp/server_context.h>

#include <chrono>
#include <condition_variable>
#include <list>
#include <memory>
#include <mutex>
#include <thread>

namespace modalfold::server {

class StreamWatchdog {
 public:
  /// 0 = streams are never cancelled for not being read.
  explicit StreamWatchdog(std::chrono::milliseconds idle_timeout);
  ~StreamWatchdog();
  StreamWatchdog(const StreamWatchdog&) = delete;
  StreamWatchdog& operator=(const StreamWatchdog&) = delete;

  struct Entry;
  /// A stream under watch while this lives; brackets each Write with begin/end_write.
  class Watch {
   public:
    Watch(StreamWatchdog& watchdog, std::list<Entry>::iterator entry);
    ~Watch();
    Watch(const Watch&) = delete;
    Watch& operator=(const Watch&) = delete;
    void begin_write();
    void end_write();
    /// True once the watchdog cancelled the call (the client stopped reading).
    bool timed_out() const;

   private:
    StreamWatchdog& watchdog_;
    std::list<Entry>::iterator entry_;
  };
  std::unique_ptr<Watch> watch(grpc::ServerContext& context);

  std::chrono::milliseconds idle_timeout() const { return idle_timeout_; }

  struct Entry {
    grpc::ServerContext* context = nullptr;
    bool writing = false;
    std::chrono::steady_clock::time_point write_started;
    bool timed_out = false;
  };

 private:
  void run();

  const std::chrono::milliseconds idle_timeout_;
  mutable std::mutex mutex_;
  std::condition_variable stop_;
  bool stopping_ = false;
  std::list<Entry> entries_;
  std::thread thread_;
};

/// writer.Write(message) with the watchdog timing it.
template <class Writer, class Message>
bool write_watched(StreamWatchdog::Watch& watch, Writer& writer, const Message& message) {
  watch.begin_write();
  const bool written = writer.Write(message);
  watch.end_write();
  return written;
}

}  // namespace modalfold::server
