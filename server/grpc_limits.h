#pragma once
/// What each of modalfoldd's gRPC servers bounds in gRPC itself, before our handlers see a
/// call: a ResourceQuota of its own (memory for gRPC's buffers, threads), the receive limit,
/// concurrent streams per connection, keepalive enforcement, its connections' idle time and
/// age and a call's header size (the main port's from the flags), and for the health port (the
/// one door without a token) its stream window and read buffers. One function applies either
/// set to a ServerBuilder.
///
/// gRPC 1.51 checks the receive limit only once a message is whole: its transport opens a
/// stream's window to the length the message's header announces and buffers it all. Its
/// ResourceQuota bounds that only after the fact (past it, a reclaimer cancels streams, one
/// per sweep, racing the arrivals), so the health port's connections come through a guard
/// (health_port_guard.h) that closes one once a request passes one stream window; the port's
/// small quota, single stream per connection and small read buffers stay as a second line
/// (docs/operations.md, tests/server/health_port_memory_test.cpp).

#include <grpcpp/server_builder.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>

#include "server/health_port_guard.h"
#include "server/server_options.h"

namespace modalfold::server {

struct GrpcServerLimits {
  std::string quota_name;          ///< the ResourceQuota's name (gRPC's traces)
  std::size_t quota_bytes = 0;     ///< gRPC's buffers on this server: requests, responses
  int max_threads = 0;             ///< the quota's thread cap
  int max_receive_bytes = 0;       ///< largest request message
  int max_concurrent_streams = 0;  ///< per HTTP/2 connection
  // The rest is gRPC's default where 0.
  std::chrono::milliseconds max_connection_idle{0};       ///< a connection without calls is closed
  std::chrono::milliseconds max_connection_age{0};        ///< every connection is closed this late
  std::chrono::milliseconds max_connection_age_grace{0};  ///< then its calls get this long
  int max_metadata_bytes = 0;                             ///< a call's headers
  /// A stream's initial HTTP/2 window and the largest frame accepted; nonzero also turns off
  /// BDP probing, which would grow both.
  int stream_window_bytes = 0;
  int tcp_read_chunk_bytes = 0;  ///< the largest buffer one socket read fills
};

/// The main port: the quota a share of the memory budget, the rest from the flags.
GrpcServerLimits main_port_limits(const ServiceOptions& s, std::int64_t memory_budget);
/// The health port (--health-listen): small fixed bounds that probes fit in.
GrpcServerLimits health_port_limits();

/// What the health port's guard lets a connection send before closing it (health_port_guard.h).
HealthGuardLimits health_guard_limits();

void apply_grpc_limits(const GrpcServerLimits& limits, grpc::ServerBuilder& builder);

}  // namespace modalfold::server
