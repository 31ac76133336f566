#pragma once
/// Secure defaults for the listening address. A daemon reachable from other hosts without
/// a token would let anyone who reaches it read, run and delete everyone's work, so that
/// refuses to start unless asked for explicitly (--insecure); a token sent in plaintext
/// across a network can be read on the way, which is worth a warning at start.

#include <string>
#include <vector>

#include "core/common/status.h"
#include "server/server_options.h"

namespace modalfold::server {

/// True when only this host can connect: 127.0.0.0/8, [::1], localhost, a unix: socket,
/// or no listener at all. Wildcards (0.0.0.0, [::]) and other names are not.
bool is_loopback_listen(const std::string& address);

/// FAILED_PRECONDITION, naming the address and the way out, for a non-loopback --listen
/// without --auth-token-file / --auth-tokens and without --insecure.
Status check_listen_policy(const ServerOptions& options);

/// What start logs as warnings: --insecure in use on a non-loopback address; tokens over
/// plaintext on a non-loopback address.
std::vector<std::string> listen_warnings(const ServerOptions& options);

}  // namespace modalfold::server
