#pragma once
/// modalfoldd's configuration, parsed from its flags (and nothing else):
///
///   --listen ADDR           address to listen on (default 127.0.0.1:50051; port 0 = any free)
///   --health-listen ADDR    also serve grpc.health.v1 alone there: plaintext, no token, a
///                           kHealthMaxReceiveBytes receive limit (default: no such port)
///   --data-dir DIR          keep sessions and jobs in DIR (default: memory only)
///   --workers N             computation threads (default 2)
///   --max-sessions N        sessions held at once (default 64)
///   --max-vertices N        largest mesh accepted (default 4000000)
///   --max-queued-jobs N     computations waiting for a worker (default 16)
///   --session-ttl DURATION  evict sessions idle this long: 24h, 30m, 90s, 500ms; 0 = never
///                           (default 24h)
///   --tls-cert F --tls-key F  serve TLS with this PEM certificate chain and key (both or neither)
///   --auth-token-file F     require "authorization: Bearer <token>" with the token in F
///   --auth-tokens F         one "tenant-name token [quotas]" line per tenant (tenants.h)
///   --max-sessions-per-tenant N, --max-queued-jobs-per-tenant N,
///   --max-computations-per-tenant N   per-tenant quotas (default 0 = only the server's)
///   --tenant-memory-share F|SIZE      one tenant's share of --max-memory (default: all of it)
///   --job-ttl DURATION      done jobs expire this long after their last change (168h)
///   --max-jobs-per-tenant N job records kept per tenant (default 100; 0 = no cap)
///   --insecure              allow a non-loopback --listen without tokens (listen_policy.h)
///   --log-level L           trace | debug | info | warn | error (default info)
///   Admission, time and gRPC limits (docs/operations.md): --max-memory SIZE,
///   --max-threads-per-job N, --max-modes N, --max-steps N, --max-newton-iterations N,
///   --max-design-iterations N, --max-faces N, --max-job-seconds N, --stream-idle-timeout D,
///   --max-receive-bytes N, --max-concurrent-streams N, --max-rpc-threads N,
///   --max-connection-idle D, --max-connection-age D, --max-connection-age-grace D,
///   --max-metadata-bytes N
///   --help                  print this and exit
///
/// Flags take their value as the next argument or after '=' (--workers=4).

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "server/admission_limits.h"
#include "server/tenant_quotas.h"

namespace modalfold::server {

/// The health port's receive limit: a HealthCheckRequest is a service name (ours is 22
/// bytes), so anything near this is not a health check, and is refused before it is parsed.
inline constexpr int kHealthMaxReceiveBytes = 4 * 1024;

/// Everything the service needs, with or without a network listener (EmbeddedServer).
struct ServiceOptions {
  std::string data_dir;  ///< "" = memory only
  int workers = 2;
  int max_sessions = 64;
  /// A sanity bound only: the memory budget decides what fits (a 320×320 sheet, 103k
  /// vertices, is admitted where memory allows).
  int max_vertices = 4'000'000;
  int max_queued_jobs = 16;
  std::chrono::milliseconds session_ttl{std::chrono::hours(24)};  ///< 0 = never
  std::string auth_token_file;                                    ///< "" = no authentication
  std::string auth_tokens_file;  ///< "tenant token" lines; "" = none (tenants.h)
  // Per-tenant quotas; 0 = only the server-wide limit.
  int max_sessions_per_tenant = 0;
  int max_queued_jobs_per_tenant = 0;   ///< design jobs queued or running
  int max_computations_per_tenant = 0;  ///< streaming computations and design jobs in flight
  /// What one tenant's computations in flight may reserve of the memory budget together: a
  /// fraction of it in (0, 1], or bytes when tenant_memory_share_bytes > 0; 0 = all of it.
  double tenant_memory_share_fraction = 0;
  std::int64_t tenant_memory_share_bytes = 0;
  // Job retention (job_runner.h).
  std::chrono::milliseconds job_ttl{std::chrono::hours(7 * 24)};  ///< 0 = never
  int max_jobs_per_tenant = 100;                                  ///< 0 = no cap
  /// Whether CreateSession may read `mesh.path` files (relative to mesh_base_dir, "" = the
  /// working directory). Off for modalfoldd: a remote client must not make the server read
  /// its files; the embedded server turns it on (same process, same user).
  bool allow_mesh_paths = false;
  std::string mesh_base_dir;
  /// Largest response message (and both directions of the in-process channel; requests to
  /// the server are bounded by max_receive_bytes). 64 MiB carries a 2.7M-value float64
  /// array, e.g. a Step's positions for ~900k vertices; GetMode chunks stay far below.
  int max_message_bytes = 64 * 1024 * 1024;
  /// How long shutdown drains (health NOT_SERVING) waiting for in-flight calls to finish
  /// before cancelling them.
  std::chrono::milliseconds shutdown_grace{std::chrono::seconds(5)};

  // ---- admission, time and gRPC limits (docs/operations.md) ----
  std::int64_t max_memory_bytes = 0;  ///< the computations' budget; 0 = default_memory_budget()
  AdmissionLimits limits;
  /// A stream whose client has not taken a message for this long is cancelled; 0 = never.
  std::chrono::milliseconds stream_idle_timeout{std::chrono::seconds(60)};
  int max_receive_bytes = 64 * 1024 * 1024;  ///< largest request message
  int max_concurrent_streams = 100;          ///< per HTTP/2 connection
  int max_rpc_threads = 64;                  ///< gRPC's ResourceQuota thread cap
  // The main port's connections (grpc_limits.h); 0 = gRPC's default (no limit).
  /// A connection without a call for this long is closed (GOAWAY): clients reconnect when
  /// they next call, and an abandoned connection stops holding gRPC's memory.
  std::chrono::milliseconds max_connection_idle{std::chrono::minutes(30)};
  /// Every connection is told to go away this long after it opened (new calls then open
  /// another, which spreads clients over replicas again)...
  std::chrono::milliseconds max_connection_age{std::chrono::hours(4)};
  /// ...and the calls still on it after this much more are cancelled: a day, so that a long
  /// computation's stream is not cut (--max-job-seconds bounds computations).
  std::chrono::milliseconds max_connection_age_grace{std::chrono::hours(24)};
  /// A call's headers (authorization, path, user agent...): gRPC's own 8 KiB, named here.
  int max_metadata_bytes = 8 * 1024;
};

struct ServerOptions {
  std::string listen = "127.0.0.1:50051";  ///< "" = no listening port (in-process only)
  /// A port serving only the health service, for probes without a token; "" = none.
  std::string health_listen;
  std::string tls_cert_file;
  std::string tls_key_file;
  std::string log_level = "info";
  /// Serve a non-loopback --listen without tokens (refused otherwise; listen_policy.h).
  bool insecure = false;
  ServiceOptions service;
};

struct ParsedFlags {
  ServerOptions options;
  bool help = false;
};

/// Parses argv[1..]. Errors are INVALID_ARGUMENT with a one-line message naming the flag.
StatusOr<ParsedFlags> parse_server_flags(const std::vector<std::string>& args);
/// The --help text.
std::string server_usage();
/// "4G", "512M", "1536MiB", "2000000000": a byte count with an optional binary suffix.
StatusOr<std::int64_t> parse_byte_size(const std::string& text);
/// --tenant-memory-share's value (and memory-share= in --auth-tokens): a fraction of the
/// budget in (0, 1] ("0.25"), or a size ("512M").
StatusOr<MemoryShare> parse_memory_share(const std::string& text);
/// "24h", "30m", "90s", "500ms", "0".
StatusOr<std::chrono::milliseconds> parse_duration(const std::string& text);

}  // namespace modalfold::server
