#pragma once
/// A Client whose server runs in this process (server/embedded_server.h), reached through an
/// in-process channel: no port, no network. What the `modalfold` CLI uses unless --server is
/// given. A separate library from the client's, as it links the whole service.

#include <string>

#include "client/client.h"
#include "core/common/status.h"

namespace modalfold {

struct EmbeddedOptions {
  std::string data_dir;    ///< durable session store; empty = in memory
  int worker_threads = 0;  ///< job workers; 0 = the server's default
  int max_vertices = 0;    ///< largest mesh accepted; 0 = the server's default
  CallDeadlines deadlines;
  RetryPolicy retry;
};

/// Starts the service in this process; the client keeps it alive and reads mesh files by path.
StatusOr<Client> start_embedded_client(const EmbeddedOptions& options = {});

}  // namespace modalfold
