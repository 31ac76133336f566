#include "server/server_options.h"

#include <fmt/format.h>

#include <charconv>
#include <functional>
#include <limits>
#include <map>
#include <optional>

namespace modalfold::server {
namespace {

/// Largest --workers: each worker is a thread that may hold a factorization of its own, and
/// past a few per core they only add memory (the machines this serves have tens of cores).
constexpr int kMaxWorkers = 1024;
/// Smallest --max-receive-bytes: room for a small scene and the metadata of any call.
constexpr int kMinReceiveBytes = 4096;
/// Smallest --max-metadata-bytes: a call's standard headers and a bearer token.
constexpr int kMinMetadataBytes = 1024;
/// Smallest --max-rpc-threads: a stream holds a thread, and health checks need one more.
constexpr int kMinRpcThreads = 4;
/// Largest TCP port.
constexpr int kMaxPort = 65535;

StatusOr<int> parse_count(const std::string& flag, const std::string& text, int min,
                          int max = std::numeric_limits<int>::max()) {
  int value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || value < min || value > max) {
    if (max == std::numeric_limits<int>::max()) {
      return invalid_argument(
          fmt::format("{}: expected an integer >= {}, got \"{}\"", flag, min, text));
    }
    return invalid_argument(
        fmt::format("{}: expected an integer in [{}, {}], got \"{}\"", flag, min, max, text));
  }
  return value;
}

/// host:port (a name, IPv4, or [IPv6]) with a port in [0, 65535], or a unix: socket path.
/// gRPC itself takes a port above 65535 modulo 65536 and serves on another port.
Status check_listen_address(const std::string& flag, const std::string& address) {
  if (address.rfind("unix:", 0) == 0) return {};
  const std::size_t colon = address.rfind(':');
  const std::string port = colon == std::string::npos ? std::string() : address.substr(colon + 1);
  int value = -1;
  const auto [end, error] = std::from_chars(port.data(), port.data() + port.size(), value);
  if (port.empty() || error != std::errc() || end != port.data() + port.size() || value < 0 ||
      value > kMaxPort) {
    return invalid_argument(
        fmt::format("{}: expected HOST:PORT with a port in [0, {}] (or unix:PATH), got \"{}\"",
                    flag, kMaxPort, address));
  }
  return {};
}

}  // namespace

StatusOr<std::int64_t> parse_byte_size(const std::string& text) {
  std::int64_t value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  const std::string unit(end, text.data() + text.size());
  static const std::map<std::string, int> kShift = {{"", 0},     {"K", 10},   {"KiB", 10},
                                                    {"M", 20},   {"MiB", 20}, {"G", 30},
                                                    {"GiB", 30}, {"T", 40},   {"TiB", 40}};
  const auto it = kShift.find(unit);
  if (error != std::errc() || end == text.data() || value <= 0 || it == kShift.end() ||
      value > (std::numeric_limits<std::int64_t>::max() >> it->second)) {
    return invalid_argument(
        fmt::format("expected a size like 4G, 512M or a byte count, got \"{}\"", text));
  }
  return value << it->second;
}

StatusOr<MemoryShare> parse_memory_share(const std::string& text) {
  double fraction = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), fraction);
  if (error == std::errc() && end == text.data() + text.size() && fraction <= 1.0) {
    if (!(fraction > 0.0))
      return invalid_argument(fmt::format("a fraction must be in (0, 1], got \"{}\"", text));
    return MemoryShare{fraction, 0};
  }
  auto size = parse_byte_size(text);
  if (!size.ok()) {
    return invalid_argument(fmt::format(
        "expected a fraction of --max-memory in (0, 1] like 0.25, or a size like 512M, got \"{}\"",
        text));
  }
  return MemoryShare{0, *size};
}

StatusOr<std::chrono::milliseconds> parse_duration(const std::string& text) {
  if (text == "0") return std::chrono::milliseconds(0);
  std::int64_t value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  const std::string unit(end, text.data() + text.size());
  static const std::map<std::string, std::int64_t> kUnitMs = {
      {"ms", 1}, {"s", 1000}, {"m", 60'000}, {"h", 3'600'000}};
  const auto it = kUnitMs.find(unit);
  if (error != std::errc() || end == text.data() || value < 0 || it == kUnitMs.end() ||
      value > std::numeric_limits<std::int64_t>::max() / it->second) {
    return invalid_argument(
        fmt::format("expected a duration like 24h, 30m, 90s or 500ms, got \"{}\"", text));
  }
  return std::chrono::milliseconds(value * it->second);
}

namespace {

/// A flag's parser: stores the value it reads, or says what is wrong with it.
using Setter = std::function<Status(const std::string& flag, const std::string& value)>;
using FlagTable = std::map<std::string, Setter>;

/// A whole number in [min, max].
Setter count_setter(int& target, int min, int max = std::numeric_limits<int>::max()) {
  return [&target, min, max](const std::string& flag, const std::string& value) -> Status {
    auto n = parse_count(flag, value, min, max);
    if (!n.ok()) return n.status();
    target = *n;
    return {};
  };
}

/// A listening address (check_listen_address).
Setter address_setter(std::string& target) {
  return [&target](const std::string& flag, const std::string& value) -> Status {
    MODALFOLD_RETURN_IF_ERROR(check_listen_address(flag, value));
    target = value;
    return {};
  };
}

/// A non-empty string.
Setter text_setter(std::string& target) {
  return [&target](const std::string& flag, const std::string& value) -> Status {
    if (value.empty()) return invalid_argument(fmt::format("{}: must not be empty", flag));
    target = value;
    return {};
  };
}

/// A duration such as 90s, 5m or 168h.
Setter duration_setter(std::chrono::milliseconds& target) {
  return [&target](const std::string& flag, const std::string& value) -> Status {
    auto span = parse_duration(value);
    if (!span.ok()) return invalid_argument(fmt::format("{}: {}", flag, span.status().message()));
    target = *span;
    return {};
  };
}

/// Admission, time and gRPC limits (docs/operations.md).
void add_limit_flags(ServiceOptions& s, int& max_job_seconds, FlagTable& flags) {
  AdmissionLimits& caps = s.limits;
  flags.insert({
      {"--max-memory",
       [&s](const std::string& flag, const std::string& value) -> Status {
         auto size = parse_byte_size(value);
         if (!size.ok())
           return invalid_argument(fmt::format("{}: {}", flag, size.status().message()));
         s.max_memory_bytes = *size;
         return {};
       }},
      {"--max-threads-per-job", count_setter(caps.max_threads_per_job, 1, kMaxWorkers)},
      {"--max-modes", count_setter(caps.max_modes, 1)},
      {"--max-steps", count_setter(caps.max_steps, 1)},
      {"--max-newton-iterations", count_setter(caps.max_newton_iterations, 1)},
      {"--max-design-iterations", count_setter(caps.max_design_iterations, 1)},
      {"--max-faces", count_setter(caps.max_faces, 1)},
      {"--max-vertices", count_setter(s.max_vertices, 3)},
      {"--max-job-seconds", count_setter(max_job_seconds, 0)},
      {"--stream-idle-timeout", duration_setter(s.stream_idle_timeout)},
      {"--max-receive-bytes", count_setter(s.max_receive_bytes, kMinReceiveBytes)},
      {"--max-concurrent-streams", count_setter(s.max_concurrent_streams, 1)},
      {"--max-rpc-threads", count_setter(s.max_rpc_threads, kMinRpcThreads)},
      {"--max-connection-idle", duration_setter(s.max_connection_idle)},
      {"--max-connection-age", duration_setter(s.max_connection_age)},
      {"--max-connection-age-grace", duration_setter(s.max_connection_age_grace)},
      {"--max-metadata-bytes", count_setter(s.max_metadata_bytes, kMinMetadataBytes)},
  });
}

/// Where the daemon listens, what it keeps, how it logs.
void add_service_flags(ServerOptions& o, FlagTable& flags) {
  ServiceOptions& s = o.service;
  flags.insert({
      {"--listen", address_setter(o.listen)},
      {"--health-listen", address_setter(o.health_listen)},
      {"--data-dir", text_setter(s.data_dir)},
      {"--workers", count_setter(s.workers, 1, kMaxWorkers)},
      {"--max-sessions", count_setter(s.max_sessions, 1)},
      {"--max-queued-jobs", count_setter(s.max_queued_jobs, 1)},
      {"--session-ttl", duration_setter(s.session_ttl)},
      {"--tls-cert", text_setter(o.tls_cert_file)},
      {"--tls-key", text_setter(o.tls_key_file)},
      {"--log-level",
       [&o](const std::string& flag, const std::string& value) -> Status {
         if (value != "trace" && value != "debug" && value != "info" && value != "warn" &&
             value != "error") {
           return invalid_argument(fmt::format(
               "{}: expected trace, debug, info, warn or error, got \"{}\"", flag, value));
         }
         o.log_level = value;
         return {};
       }},
  });
}

/// Tokens, tenants' quotas and job retention (tenants.h, job_runner.h).
void add_tenant_flags(ServiceOptions& s, FlagTable& flags) {
  flags.insert({
      {"--auth-token-file", text_setter(s.auth_token_file)},
      {"--auth-tokens", text_setter(s.auth_tokens_file)},
      {"--max-sessions-per-tenant", count_setter(s.max_sessions_per_tenant, 0)},
      {"--max-queued-jobs-per-tenant", count_setter(s.max_queued_jobs_per_tenant, 0)},
      {"--max-computations-per-tenant", count_setter(s.max_computations_per_tenant, 0)},
      {"--tenant-memory-share",
       [&s](const std::string& flag, const std::string& value) -> Status {
         auto share = parse_memory_share(value);
         if (!share.ok())
           return invalid_argument(fmt::format("{}: {}", flag, share.status().message()));
         s.tenant_memory_share_fraction = share->fraction;
         s.tenant_memory_share_bytes = share->bytes;
         return {};
       }},
      {"--max-jobs-per-tenant", count_setter(s.max_jobs_per_tenant, 0)},
      {"--job-ttl", duration_setter(s.job_ttl)},
  });
}

/// Applies each of `args` ("--flag value", "--flag=value", or a flag without a value).
Status read_args(const std::vector<std::string>& args, const FlagTable& flags,
                 ParsedFlags& parsed) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    std::string flag = args[i];
    if (flag == "--help" || flag == "-h") {
      parsed.help = true;
      continue;
    }
    if (flag == "--insecure") {  // the one flag without a value
      parsed.options.insecure = true;
      continue;
    }
    std::optional<std::string> value;
    if (const auto eq = flag.find('='); flag.rfind("--", 0) == 0 && eq != std::string::npos) {
      value = flag.substr(eq + 1);
      flag = flag.substr(0, eq);
    }
    const auto it = flags.find(flag);
    if (it == flags.end()) return invalid_argument(fmt::format("unknown flag \"{}\"", args[i]));
    if (!value) {
      if (i + 1 >= args.size()) return invalid_argument(fmt::format("{}: missing value", flag));
      value = args[++i];
    }
    MODALFOLD_RETURN_IF_ERROR(it->second(flag, *value));
  }
  return {};
}

}  // namespace

StatusOr<ParsedFlags> parse_server_flags(const std::vector<std::string>& args) {
  ParsedFlags parsed;
  ServerOptions& o = parsed.options;
  int max_job_seconds = -1;
  FlagTable flags;
  add_limit_flags(o.service, max_job_seconds, flags);
  add_service_flags(o, flags);
  add_tenant_flags(o.service, flags);
  MODALFOLD_RETURN_IF_ERROR(read_args(args, flags, parsed));
  if (max_job_seconds >= 0)
    o.service.limits.max_job_duration = std::chrono::seconds(max_job_seconds);
  if (o.tls_cert_file.empty() != o.tls_key_file.empty()) {
    return invalid_argument("--tls-cert and --tls-key must be given together");
  }
  return parsed;
}

std::string server_usage() {
  return R"(usage: modalfoldd [flags]

Serves the modalfold.v1.ModalFold gRPC API (plus grpc.health.v1 and server reflection).

  --listen ADDR            address to listen on (default 127.0.0.1:50051); with tokens,
                           every call there needs one (health and reflection too)
  --health-listen ADDR     serve grpc.health.v1 alone on ADDR too: plaintext, no token,
                           requests of at most 4 KiB (for probes; default: none)
  --data-dir DIR           keep sessions and jobs in DIR (default: memory only)
  --workers N              computation threads, 1 to 1024 (default 2)
  --max-sessions N         sessions held at once (default 64)
  --max-vertices N         largest mesh accepted, in vertices (default 4000000); the
                           memory budget is the real gate
  --max-queued-jobs N      computations waiting for a worker (default 16)
  --session-ttl DURATION   evict sessions idle this long: 24h, 30m, 90s, 500ms, 0 = never
                           (default 24h)
  --tls-cert F --tls-key F serve TLS with this PEM certificate chain and private key
  --auth-token-file F      require "authorization: Bearer <token>", token read from F
  --auth-tokens F          tenants: one "tenant-name token" pair per line of F; each
                           tenant sees only its own sessions and jobs. A line may add
                           quotas of its own: sessions=N queued-jobs=N computations=N
                           memory-share=F|SIZE (they override the flags below for it)
  --max-sessions-per-tenant N      sessions one tenant may hold (default 0 = no own cap)
  --max-queued-jobs-per-tenant N   design jobs one tenant may have queued or running (0)
  --max-computations-per-tenant N  computations one tenant may have in flight (0)
  --tenant-memory-share F|SIZE     memory one tenant's computations in flight may reserve
                           together: a fraction of --max-memory (0.25) or a size (512M);
                           default all of the budget
  --job-ttl DURATION       done jobs expire this long after their last change (168h)
  --max-jobs-per-tenant N  job records kept per tenant, oldest done dropped (default 100)
  --insecure               serve a non-loopback --listen without tokens (refused otherwise)
  --log-level LEVEL        trace | debug | info | warn | error (default info)

Admission control and limits (docs/operations.md):
  --max-memory SIZE        memory budget of the computations in flight, e.g. 4G, 512M
                           (default: the smallest of the cgroup limit, the address-space
                           limit (ulimit -v) and physical memory, less 15 %, at least 256 MiB)
  --max-threads-per-job N  threads one computation may use; more are clamped (default:
                           the machine's hardware threads)
  --max-modes N            modes one call may compute (default 1000)
  --max-steps N            extrapolation steps (default 10000)
  --max-newton-iterations N  Newton iterations per solve (default 1000)
  --max-design-iterations N  design job iterations (default 10000)
  --max-faces N            largest mesh accepted, in faces (default 8000000)
  --max-job-seconds N      a computation running longer ends DEADLINE_EXCEEDED, keeping
                           what it produced so far; 0 = no limit (default 0)
  --stream-idle-timeout D  cancel a stream its client has not read for D (default 60s)
  --max-receive-bytes N    largest request message (default 67108864)
  --max-concurrent-streams N  concurrent calls per connection (default 100)
  --max-rpc-threads N      gRPC threads serving calls (default 64)
  --max-connection-idle D  close a connection without calls for D (default 30m; 0 = never)
  --max-connection-age D   tell every connection to go away D after it opened (default 4h;
                           0 = never); its calls still running
  --max-connection-age-grace D  D later are cancelled (default 24h; 0 = never)
  --max-metadata-bytes N   largest headers of a call (default 8192, at least 1024)
  --help                   print this help and exit

SIGTERM or SIGINT shuts down gracefully: health NOT_SERVING and new calls refused while the
calls in flight finish (up to 5 s), then what is left and the jobs are cancelled, state flushed.
)";
}

}  // namespace modalfold::server
