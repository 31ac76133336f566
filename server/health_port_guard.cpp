#include "server/health_port_guard.h"

#include <grpcpp/server_posix.h>
#include <poll.h>
#include <spdlog/spdlog.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

#include "server/listen_sockets.h"

namespace modalfold::server {

/// One read's worth, per direction and connection: what the guard itself holds. gRPC's
/// health port reads in chunks of the same size (grpc_limits.cpp).
constexpr std::size_t kRelayChunkBytes = 4 * 1024;

/// Bytes read from one side and not yet written to the other (a member of the guard's
/// connections, so not in the anonymous namespace).
struct RelayBuffer {
  std::array<std::uint8_t, kRelayChunkBytes> bytes{};
  std::size_t begin = 0;
  std::size_t end = 0;
  bool empty() const { return begin == end; }
};

namespace {

enum class RelayResult { kOpen, kClosed };

/// poll's report that a side is closed or failed, whatever was asked: ends the connection
/// (relaying on would spin, poll reporting it again at once).
constexpr short kHungUp = POLLHUP | POLLERR | POLLNVAL;
/// Out of descriptors (or kernel memory), a waiting connection cannot be accepted and its
/// listener stays readable: the guard pauses this long instead of spinning on it.
constexpr std::chrono::milliseconds kAcceptBackoff{10};
/// ...and says so in the log at most this often.
constexpr std::chrono::minutes kAcceptWarningInterval{1};

/// Moves what it can from `from` to `to` without blocking: reads only once the last read is
/// written, so the buffer never holds more than one chunk. `meter` (the client's side)
/// judges each read before any of it is written on.
RelayResult relay_once(int from, int to, RelayBuffer& buffer, Http2RequestMeter* meter) {
  if (buffer.empty()) {
    const ssize_t n = ::recv(from, buffer.bytes.data(), buffer.bytes.size(), MSG_DONTWAIT);
    if (n == 0) return RelayResult::kClosed;
    if (n < 0) return errno == EAGAIN || errno == EINTR ? RelayResult::kOpen : RelayResult::kClosed;
    buffer.begin = 0;
    buffer.end = static_cast<std::size_t>(n);
    if (meter != nullptr) {
      const Status verdict = meter->consume({buffer.bytes.data(), buffer.end});
      if (!verdict.ok()) {
        spdlog::debug("health port: closing a connection: {}", verdict.message());
        return RelayResult::kClosed;
      }
    }
  }
  const ssize_t n = ::send(to, buffer.bytes.data() + buffer.begin, buffer.end - buffer.begin,
                           MSG_DONTWAIT | MSG_NOSIGNAL);
  if (n < 0) return errno == EAGAIN || errno == EINTR ? RelayResult::kOpen : RelayResult::kClosed;
  buffer.begin += static_cast<std::size_t>(n);
  return RelayResult::kOpen;
}

/// What poll should wait for on one side: to read when its inbound buffer is empty, to
/// write when the buffer toward it holds bytes.
short wanted_events(const RelayBuffer& from_it, const RelayBuffer& to_it) {
  return static_cast<short>((from_it.empty() ? POLLIN : 0) | (to_it.empty() ? 0 : POLLOUT));
}

}  // namespace

/// A client's connection and the socket pair end that leads to the health server.
struct HealthPortGuard::Connection {
  Connection(int client, int inner, const Http2RequestLimits& limits)
      : client_fd(client), inner_fd(inner), meter(limits) {}
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;
  ~Connection() {
    ::close(client_fd);
    ::close(inner_fd);  // gRPC reads end-of-file and drops its transport
  }
  int client_fd;
  int inner_fd;
  Http2RequestMeter meter;
  RelayBuffer inbound;   ///< client → gRPC
  RelayBuffer outbound;  ///< gRPC → client
};

StatusOr<std::unique_ptr<HealthPortGuard>> HealthPortGuard::start(const std::string& address,
                                                                  grpc::Server& server,
                                                                  const HealthGuardLimits& limits) {
  auto sockets = open_listen_sockets(address);
  if (!sockets.ok()) return sockets.status();
  std::unique_ptr<HealthPortGuard> guard(new HealthPortGuard(server, limits));
  guard->listen_fds_ = sockets->fds;
  guard->port_ = sockets->port;
  guard->wake_fd_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (guard->wake_fd_ < 0) return internal_error("health port: cannot create an eventfd");
  guard->thread_ = std::thread([g = guard.get()] { g->run(); });
  return guard;
}

HealthPortGuard::HealthPortGuard(grpc::Server& server, const HealthGuardLimits& limits)
    : server_(server), limits_(limits) {}

HealthPortGuard::~HealthPortGuard() {
  stop();
  if (wake_fd_ >= 0) ::close(wake_fd_);
}

void HealthPortGuard::stop() {
  if (stopping_.exchange(true)) return;
  const std::uint64_t one = 1;
  if (wake_fd_ >= 0 && ::write(wake_fd_, &one, sizeof one) < 0) {
    spdlog::warn("health port: cannot wake the relay thread");
  }
  if (thread_.joinable()) thread_.join();
  connections_.clear();
  for (int fd : listen_fds_) ::close(fd);  // a connection attempt from now on is refused
  listen_fds_.clear();
}

void HealthPortGuard::run() {
  std::vector<pollfd> polled;
  while (!stopping_.load()) {
    polled.clear();
    polled.push_back({wake_fd_, POLLIN, 0});
    for (int fd : listen_fds_) polled.push_back({fd, POLLIN, 0});
    for (const auto& c : connections_) {
      polled.push_back({c->client_fd, wanted_events(c->inbound, c->outbound), 0});
      polled.push_back({c->inner_fd, wanted_events(c->outbound, c->inbound), 0});
    }
    if (::poll(polled.data(), polled.size(), -1) < 0) {
      if (errno == EINTR) continue;
      spdlog::error("health port: poll failed; the port stops serving");
      return;
    }
    if (polled[0].revents != 0) break;
    const std::size_t first_connection = 1 + listen_fds_.size();
    relay(first_connection, polled);
    for (std::size_t i = 0; i < listen_fds_.size(); ++i) {
      if (polled[1 + i].revents != 0) accept_connections(listen_fds_[i]);
    }
  }
}

/// Relays each connection poll saw activity on (`polled` from `first_poll_index` on, two per
/// connection in connections_' order) and drops those that closed.
void HealthPortGuard::relay(std::size_t first_poll_index, const std::vector<pollfd>& polled) {
  std::size_t kept = 0;  // the open connections, compacted in place (no allocation per wake)
  for (std::size_t k = 0; k < connections_.size(); ++k) {
    Connection& c = *connections_[k];
    const std::size_t at = first_poll_index + 2 * k;
    bool closed = false;
    if ((polled[at].revents & kHungUp) != 0) {
      closed = true;  // the client is gone: nothing it sent still matters
    } else if ((polled[at + 1].revents & kHungUp) != 0) {
      // gRPC closed its end (idle, age, a protocol error): pass on its last words (a GOAWAY).
      relay_once(c.inner_fd, c.client_fd, c.outbound, nullptr);
      closed = true;
    } else if (polled[at].revents != 0 || polled[at + 1].revents != 0) {
      closed = relay_once(c.client_fd, c.inner_fd, c.inbound, &c.meter) == RelayResult::kClosed ||
               relay_once(c.inner_fd, c.client_fd, c.outbound, nullptr) == RelayResult::kClosed;
    }
    if (closed) continue;
    if (kept != k) connections_[kept] = std::move(connections_[k]);
    ++kept;
  }
  connections_.resize(kept);  // destroys the closed ones, closing their sockets
}

/// Takes every connection waiting on `listen_fd`; past max_connections, closes them at once
/// (a prober retries; holding them would let a caller pin the guard's memory).
void HealthPortGuard::accept_connections(int listen_fd) {
  for (;;) {
    const int client = ::accept4(listen_fd, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (client < 0) {
      if (errno == EMFILE || errno == ENFILE || errno == ENOBUFS || errno == ENOMEM) {
        const auto now = std::chrono::steady_clock::now();
        if (now - last_accept_warning_ >= kAcceptWarningInterval) {
          spdlog::warn("health port: cannot accept a connection: {}", std::strerror(errno));
          last_accept_warning_ = now;
        }
        std::this_thread::sleep_for(kAcceptBackoff);
      }
      return;
    }
    if (connections_.size() >= limits_.max_connections) {
      spdlog::debug("health port: {} connections open; closing a new one", connections_.size());
      ::close(client);
      continue;
    }
    int pair[2];
    if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0, pair) != 0) {
      ::close(client);
      continue;
    }
    grpc::AddInsecureChannelFromFd(&server_, pair[1]);  // gRPC owns pair[1] from here
    connections_.push_back(std::make_unique<Connection>(client, pair[0], limits_.request));
  }
}

}  // namespace modalfold::server
