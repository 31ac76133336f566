#include "server/grpc_limits.h"

#include <grpcpp/resource_quota.h>

#include <algorithm>
#include <limits>

namespace modalfold::server {
namespace {

/// gRPC's own buffers on the main port (requests being received, responses being sent) may
/// use this share of the memory budget, on top of it: a 64 MiB request is 1/32 of 2 GiB.
constexpr double kRpcMemoryShare = 0.25;
/// Keepalive, on both ports: the server pings a connection idle this long and drops it if
/// the ping is not answered within the timeout; a client may ping no more often than
/// kMinClientPingInterval, and only while it has calls (a few strikes and its connection is
/// closed), so pings cannot be used to flood.
constexpr std::chrono::minutes kKeepaliveTime{2};
constexpr std::chrono::seconds kKeepaliveTimeout{20};
constexpr std::chrono::seconds kMinClientPingInterval{10};
constexpr int kMaxPingStrikes = 2;

// ---- the health port: a probe is one small unary call at a time ----
/// A probe's connection holds a few KiB (its ≤ 4 KiB request, HPACK tables, frame and read
/// buffers): this serves dozens of probes at once, and is what a flood of oversized
/// requests is cut back to (gRPC cancels streams past it).
constexpr std::size_t kHealthQuotaBytes = 256 * 1024;
/// The default health service runs on gRPC's callback threads; this caps any thread pool gRPC
/// would make for the port beyond them.
constexpr int kHealthMaxThreads = 4;
/// One Check at a time per connection (a probe makes no more; Envoy's checker waits for each
/// answer). Each stream buffers its own request (before the guard, gRPC's reclaimer cancelling
/// one stream per connection per sweep, 4 streams per connection let a flood grow the peak RSS
/// by up to 63 MB, 1 by up to 17 MB).
constexpr int kHealthMaxConcurrentStreams = 1;
/// Envoy checks every 5 s (deploy/envoy/envoy.yaml) and Kubernetes' probes reconnect each
/// time: a connection without a call for a minute is no prober's, and only holds memory.
constexpr std::chrono::minutes kHealthMaxConnectionIdle{1};
/// Every connection is renewed this often, so none holds its share of the quota for good;
/// the grace is ample for a Check in flight (probes time out after 2–5 s).
constexpr std::chrono::minutes kHealthMaxConnectionAge{10};
constexpr std::chrono::seconds kHealthMaxConnectionAgeGrace{5};
/// A probe's headers (path, authority, user agent, timeout, content type) are a few hundred
/// bytes; gRPC's default would take 8 KiB.
constexpr int kHealthMaxMetadataBytes = 4 * 1024;
/// HTTP/2's smallest allowed maximum frame size, also the stream's window before a request's
/// length is known: a request of kHealthMaxReceiveBytes fits in one frame.
constexpr int kHealthStreamWindowBytes = 16 * 1024;
/// One socket read fills at most this (gRPC's default grows to 4 MiB): a read buffer is freed
/// only once every stream holding bytes of it is, so small ones hold few streams' bytes each.
constexpr int kHealthTcpReadChunkBytes = 4 * 1024;

/// A request body the guard passes to gRPC: one stream window. Up to there gRPC's own receive
/// limit refuses an oversized request (RESOURCE_EXHAUSTED); past it the guard closes the
/// connection, so gRPC holds at most this much of any request.
constexpr std::size_t kHealthGuardBodyBytes = kHealthStreamWindowBytes;
/// A header block the guard passes: gRPC's header limit, HPACK-encoded, fits in one frame.
constexpr std::size_t kHealthGuardHeaderBlockBytes = kHealthStreamWindowBytes;
/// A probe's connection has one call open (kHealthMaxConcurrentStreams); a few more cover
/// streams gRPC refused or reset whose client has not ended them yet.
constexpr std::size_t kHealthGuardOpenStreams = 4;
/// Connections relayed at once: each holds its relay buffers (8 KiB), at most
/// kHealthGuardBodyBytes of requests in gRPC, and three file descriptors; 128 stay well
/// inside the default 1,024-descriptor limit and serve far more probers than a replica has.
constexpr std::size_t kHealthGuardMaxConnections = 128;

/// gRPC takes durations as int milliseconds; INT_MAX (24.8 days) is its "never".
int milliseconds(std::chrono::milliseconds d) {
  return static_cast<int>(std::min<std::int64_t>(d.count(), std::numeric_limits<int>::max()));
}

void apply_keepalive(grpc::ServerBuilder& builder) {
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIME_MS, milliseconds(kKeepaliveTime));
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, milliseconds(kKeepaliveTimeout));
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS,
                             milliseconds(kMinClientPingInterval));
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MAX_PING_STRIKES, kMaxPingStrikes);
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 0);
}

/// Adds the integer argument `name` unless `value` is 0 (gRPC's default).
void add_if_set(grpc::ServerBuilder& builder, const char* name, int value) {
  if (value != 0) builder.AddChannelArgument(name, value);
}

}  // namespace

GrpcServerLimits main_port_limits(const ServiceOptions& s, std::int64_t memory_budget) {
  GrpcServerLimits limits;
  limits.quota_name = "modalfoldd";
  limits.quota_bytes =
      static_cast<std::size_t>(kRpcMemoryShare * static_cast<double>(memory_budget));
  limits.max_threads = s.max_rpc_threads;
  limits.max_receive_bytes = s.max_receive_bytes;
  limits.max_concurrent_streams = s.max_concurrent_streams;
  limits.max_connection_idle = s.max_connection_idle;
  limits.max_connection_age = s.max_connection_age;
  limits.max_connection_age_grace = s.max_connection_age_grace;
  limits.max_metadata_bytes = s.max_metadata_bytes;
  return limits;
}

GrpcServerLimits health_port_limits() {
  GrpcServerLimits limits;
  limits.quota_name = "modalfoldd-health";
  limits.quota_bytes = kHealthQuotaBytes;
  limits.max_threads = kHealthMaxThreads;
  limits.max_receive_bytes = kHealthMaxReceiveBytes;
  limits.max_concurrent_streams = kHealthMaxConcurrentStreams;
  limits.max_connection_idle = kHealthMaxConnectionIdle;
  limits.max_connection_age = kHealthMaxConnectionAge;
  limits.max_connection_age_grace = kHealthMaxConnectionAgeGrace;
  limits.max_metadata_bytes = kHealthMaxMetadataBytes;
  limits.stream_window_bytes = kHealthStreamWindowBytes;
  limits.tcp_read_chunk_bytes = kHealthTcpReadChunkBytes;
  return limits;
}

HealthGuardLimits health_guard_limits() {
  HealthGuardLimits limits;
  limits.request.max_frame_bytes = kHealthStreamWindowBytes;
  limits.request.max_body_bytes = kHealthGuardBodyBytes;
  limits.request.max_header_block_bytes = kHealthGuardHeaderBlockBytes;
  limits.request.max_open_streams = kHealthGuardOpenStreams;
  limits.max_connections = kHealthGuardMaxConnections;
  return limits;
}

void apply_grpc_limits(const GrpcServerLimits& limits, grpc::ServerBuilder& builder) {
  grpc::ResourceQuota quota(limits.quota_name);
  quota.Resize(limits.quota_bytes);
  quota.SetMaxThreads(limits.max_threads);
  builder.SetResourceQuota(quota);
  builder.SetMaxReceiveMessageSize(limits.max_receive_bytes);
  builder.AddChannelArgument(GRPC_ARG_MAX_CONCURRENT_STREAMS, limits.max_concurrent_streams);
  apply_keepalive(builder);
  add_if_set(builder, GRPC_ARG_MAX_CONNECTION_IDLE_MS, milliseconds(limits.max_connection_idle));
  add_if_set(builder, GRPC_ARG_MAX_CONNECTION_AGE_MS, milliseconds(limits.max_connection_age));
  add_if_set(builder, GRPC_ARG_MAX_CONNECTION_AGE_GRACE_MS,
             milliseconds(limits.max_connection_age_grace));
  add_if_set(builder, GRPC_ARG_MAX_METADATA_SIZE, limits.max_metadata_bytes);
  if (limits.stream_window_bytes != 0) {
    builder.AddChannelArgument(GRPC_ARG_HTTP2_BDP_PROBE, 0);
    builder.AddChannelArgument(GRPC_ARG_HTTP2_STREAM_LOOKAHEAD_BYTES, limits.stream_window_bytes);
    builder.AddChannelArgument(GRPC_ARG_HTTP2_MAX_FRAME_SIZE, limits.stream_window_bytes);
  }
  add_if_set(builder, GRPC_ARG_TCP_READ_CHUNK_SIZE, limits.tcp_read_chunk_bytes);
  add_if_set(builder, GRPC_ARG_TCP_MAX_READ_CHUNK_SIZE, limits.tcp_read_chunk_bytes);
}

}  // namespace modalfold::server
