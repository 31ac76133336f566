#pragma once
/// Listening sockets of our own for an address in modalfoldd's --listen syntax (HOST:PORT
/// with a name, IPv4 or [IPv6] host, an empty host or a wildcard for every interface; or
/// unix:PATH), where gRPC is not the one to accept connections (the health port's guard).
/// A name with several addresses (localhost: 127.0.0.1 and ::1) gets a socket on each, all
/// on the one port the first was given.

#include <vector>

#include "core/common/status.h"

namespace modalfold::server {

struct ListenSockets {
  std::vector<int> fds;  ///< non-blocking, listening; the caller closes them
  int port = 0;          ///< the TCP port bound (0 for a unix socket)
};

/// INVALID_ARGUMENT when the address cannot be parsed, resolved or bound.
StatusOr<ListenSockets> open_listen_sockets(const std::string& address);

}  // namespace modalfold::server
