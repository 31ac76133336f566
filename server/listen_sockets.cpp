#include "server/listen_sockets.h"

#include <fmt/format.h>
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

namespace modalfold::server {
namespace {

/// Connections the kernel queues before they are accepted (the guard accepts at once).
constexpr int kListenBacklog = 128;

Status socket_error(const std::string& address, const char* what) {
  return invalid_argument(
      fmt::format("cannot listen on \"{}\": {}: {}", address, what, std::strerror(errno)));
}

void close_all(const std::vector<int>& fds) {
  for (int fd : fds) ::close(fd);
}

/// A non-blocking socket of `family` bound to `addr` and listening, or -1 (errno set).
int listening_socket(int family, const sockaddr* addr, socklen_t length, bool dual_stack) {
  const int fd = ::socket(family, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return -1;
  const int one = 1;
  if (family != AF_UNIX) ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (family == AF_INET6) {
    const int v6_only = dual_stack ? 0 : 1;
    ::setsockopt(fd, IPPROTO_IPV6, IPV6_V6ONLY, &v6_only, sizeof v6_only);
  }
  if (::bind(fd, addr, length) != 0 || ::listen(fd, kListenBacklog) != 0) {
    const int error = errno;
    ::close(fd);
    errno = error;
    return -1;
  }
  return fd;
}

/// unix:PATH or unix:///ABSOLUTE_PATH (gRPC's two spellings). A socket file left by an
/// earlier run is replaced, as gRPC does; any other file at PATH is an error.
StatusOr<ListenSockets> open_unix_socket(const std::string& address) {
  std::string path = address.substr(std::strlen("unix:"));
  if (path.rfind("//", 0) == 0) path = path.substr(2);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof addr.sun_path) {
    return invalid_argument(fmt::format("cannot listen on \"{}\": the path must have 1 to {} bytes",
                                        address, sizeof addr.sun_path - 1));
  }
  std::memcpy(addr.sun_path, path.data(), path.size());
  struct stat existing {};
  if (::lstat(path.c_str(), &existing) == 0 && S_ISSOCK(existing.st_mode)) ::unlink(path.c_str());
  const int fd =
      listening_socket(AF_UNIX, reinterpret_cast<const sockaddr*>(&addr), sizeof addr, false);
  if (fd < 0) return socket_error(address, "bind");
  return ListenSockets{{fd}, 0};
}

/// The port a bound socket was given.
int bound_port(int fd) {
  sockaddr_storage addr{};
  socklen_t length = sizeof addr;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &length) != 0) return 0;
  if (addr.ss_family == AF_INET) return ntohs(reinterpret_cast<sockaddr_in*>(&addr)->sin_port);
  return ntohs(reinterpret_cast<sockaddr_in6*>(&addr)->sin6_port);
}

void set_port(sockaddr* addr, int port) {
  if (addr->sa_family == AF_INET) {
    reinterpret_cast<sockaddr_in*>(addr)->sin_port = htons(static_cast<std::uint16_t>(port));
  } else {
    reinterpret_cast<sockaddr_in6*>(addr)->sin6_port = htons(static_cast<std::uint16_t>(port));
  }
}

/// HOST:PORT: a socket on every address HOST resolves to, all on one port.
StatusOr<ListenSockets> open_tcp_sockets(const std::string& address) {
  const std::size_t colon = address.rfind(':');
  if (colon == std::string::npos)
    return invalid_argument(fmt::format("no port in \"{}\"", address));
  std::string host = address.substr(0, colon);
  const std::string port = address.substr(colon + 1);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  addrinfo hints{};
  hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  const int resolved =
      ::getaddrinfo(host.empty() ? nullptr : host.c_str(), port.c_str(), &hints, &found);
  if (resolved != 0) {
    return invalid_argument(
        fmt::format("cannot listen on \"{}\": {}", address, ::gai_strerror(resolved)));
  }
  ListenSockets sockets;
  const bool one_address = found->ai_next == nullptr;
  for (addrinfo* a = found; a != nullptr; a = a->ai_next) {
    if (sockets.port != 0) set_port(a->ai_addr, sockets.port);
    const int fd = listening_socket(a->ai_family, a->ai_addr, a->ai_addrlen, one_address);
    if (fd < 0) {
      ::freeaddrinfo(found);
      close_all(sockets.fds);
      return socket_error(address, "bind");
    }
    sockets.fds.push_back(fd);
    sockets.port = bound_port(fd);
  }
  ::freeaddrinfo(found);
  return sockets;
}

}  // namespace

StatusOr<ListenSockets> open_listen_sockets(const std::string& address) {
  if (address.rfind("unix:", 0) == 0) return open_unix_socket(address);
  return open_tcp_sockets(address);
}

}  // namespace modalfold::server
