#pragma once
/// The health port's front door. gRPC 1.51 checks a request's size only once the request is
/// whole, and buffers it until then (grpc_limits.h), so what a flood of oversized requests
/// makes it hold depends on how soon its memory reclaimer runs: a race, lost on a fast
/// machine. The guard accepts the port's connections itself and hands each to the health
/// server through a socket pair, relaying bytes both ways; on the way in, an
/// Http2RequestMeter reads the client's frames, and a connection is closed the moment one
/// frame would take a stream past a health check's size, before that frame reaches gRPC. So
/// gRPC never holds more of a request than the limits, and the guard no more than one relay
/// chunk per direction and connection. One thread polls every socket.

#include <grpcpp/server.h>
#include <poll.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "core/common/status.h"
#include "server/http2_request_meter.h"

namespace modalfold::server {

struct HealthGuardLimits {
  Http2RequestLimits request;       ///< what each connection's client may send
  std::size_t max_connections = 0;  ///< connections relayed at once; more are closed at accept
};

class HealthPortGuard {
 public:
  /// Listens on `address` (listen_sockets.h) and relays every connection to `server`, a
  /// started gRPC server without ports of its own that outlives the guard.
  static StatusOr<std::unique_ptr<HealthPortGuard>> start(const std::string& address,
                                                          grpc::Server& server,
                                                          const HealthGuardLimits& limits);
  HealthPortGuard(const HealthPortGuard&) = delete;
  HealthPortGuard& operator=(const HealthPortGuard&) = delete;
  ~HealthPortGuard();

  /// The TCP port bound (0 for a unix socket).
  int port() const { return port_; }
  /// Closes the listeners and every connection, and ends the thread (idempotent).
  void stop();

 private:
  struct Connection;

  HealthPortGuard(grpc::Server& server, const HealthGuardLimits& limits);
  void run();
  void accept_connections(int listen_fd);
  void relay(std::size_t first_poll_index, const std::vector<pollfd>& polled);

  grpc::Server& server_;
  HealthGuardLimits limits_;
  std::vector<int> listen_fds_;
  int port_ = 0;
  int wake_fd_ = -1;  ///< an eventfd that stop() writes to end the poll
  std::atomic<bool> stopping_{false};
  std::vector<std::unique_ptr<Connection>> connections_;  ///< the thread's alone
  std::chrono::steady_clock::time_point last_accept_warning_{};
  std::thread thread_;
};

}  // namespace modalfold::server
