#include "server/server_options.h"

#include <gtest/gtest.h>

#include "server/listen_policy.h"

namespace modalfold::server {
namespace {

using namespace std::chrono_literals;

TEST(ServerOptions, Defaults) {
  auto parsed = parse_server_flags({});
  ASSERT_TRUE(parsed.ok());
  EXPECT_EQ(parsed->options.listen, "127.0.0.1:50051");
  EXPECT_EQ(parsed->options.service.session_ttl, 24h);
  EXPECT_TRUE(parsed->options.service.data_dir.empty());
  EXPECT_TRUE(parsed->options.health_listen.empty());
  EXPECT_FALSE(parsed->options.service.allow_mesh_paths);
  EXPECT_FALSE(parsed->help);
}

TEST(ServerOptions, EveryFlag) {
  auto parsed =
      parse_server_flags({"--listen",    "0.0.0.0:7000",      "--data-dir",  "/var/lib/mf",
                          "--workers=4", "--max-sessions",    "10",          "--max-vertices",
                          "2000",        "--max-queued-jobs", "5",           "--session-ttl",
                          "30m",         "--tls-cert",        "c.pem",       "--tls-key",
                          "k.pem",       "--auth-token-file", "t.txt",       "--log-level",
                          "debug",       "--health-listen",   "0.0.0.0:7001"});
  ASSERT_TRUE(parsed.ok()) << parsed.status().message();
  const ServerOptions& o = parsed->options;
  EXPECT_EQ(o.listen, "0.0.0.0:7000");
  EXPECT_EQ(o.health_listen, "0.0.0.0:7001");
  EXPECT_EQ(o.service.data_dir, "/var/lib/mf");
  EXPECT_EQ(o.service.workers, 4);
  EXPECT_EQ(o.service.max_sessions, 10);
  EXPECT_EQ(o.service.max_vertices, 2000);
  EXPECT_EQ(o.service.max_queued_jobs, 5);
  EXPECT_EQ(o.service.session_ttl, 30min);
  EXPECT_EQ(o.tls_cert_file, "c.pem");
  EXPECT_EQ(o.tls_key_file, "k.pem");
  EXPECT_EQ(o.service.auth_token_file, "t.txt");
  EXPECT_EQ(o.log_level, "debug");
  EXPECT_TRUE(parse_server_flags({"--help"})->help);
  EXPECT_FALSE(server_usage().empty());
}

TEST(ServerOptions, TenantRetentionAndInsecureFlags) {
  auto parsed =
      parse_server_flags({"--auth-tokens", "tenants.txt", "--max-sessions-per-tenant", "3",
                          "--max-queued-jobs-per-tenant=2", "--max-computations-per-tenant", "1",
                          "--job-ttl", "48h", "--max-jobs-per-tenant", "0", "--insecure"});
  ASSERT_TRUE(parsed.ok()) << parsed.status().message();
  const ServiceOptions& s = parsed->options.service;
  EXPECT_EQ(s.auth_tokens_file, "tenants.txt");
  EXPECT_EQ(s.max_sessions_per_tenant, 3);
  EXPECT_EQ(s.max_queued_jobs_per_tenant, 2);
  EXPECT_EQ(s.max_computations_per_tenant, 1);
  EXPECT_EQ(s.job_ttl, 48h);
  EXPECT_EQ(s.max_jobs_per_tenant, 0);
  EXPECT_TRUE(parsed->options.insecure);
  auto defaults = parse_server_flags({});
  EXPECT_EQ(defaults->options.service.job_ttl, 168h);
  EXPECT_EQ(defaults->options.service.max_jobs_per_tenant, 100);
  EXPECT_FALSE(defaults->options.insecure);
  EXPECT_EQ(parse_server_flags({"--max-jobs-per-tenant", "-1"}).status().message(),
            "--max-jobs-per-tenant: expected an integer >= 0, got \"-1\"");
}

TEST(ListenPolicy, OnlyLoopbackMayRunWithoutTokens) {
  for (const char* local :
       {"127.0.0.1:50051", "127.1.2.3:0", "[::1]:50051", "localhost:1", "unix:/tmp/s", ""}) {
    EXPECT_TRUE(is_loopback_listen(local)) << local;
  }
  for (const char* remote :
       {"0.0.0.0:50051", "[::]:50051", "10.0.0.5:50051", "example.org:1", ":50051"}) {
    EXPECT_FALSE(is_loopback_listen(remote)) << remote;
  }
  ServerOptions o;
  o.listen = "0.0.0.0:50051";
  EXPECT_EQ(check_listen_policy(o).code(), StatusCode::kFailedPrecondition);
  o.insecure = true;
  EXPECT_TRUE(check_listen_policy(o).ok());
  ASSERT_EQ(listen_warnings(o).size(), 1u);
  EXPECT_NE(listen_warnings(o)[0].find("without authentication"), std::string::npos);
  o.insecure = false;
  o.service.auth_tokens_file = "tenants";
  EXPECT_TRUE(check_listen_policy(o).ok());
  ASSERT_EQ(listen_warnings(o).size(), 1u);
  EXPECT_NE(listen_warnings(o)[0].find("plaintext"), std::string::npos);
  o.tls_cert_file = "c";
  o.tls_key_file = "k";
  EXPECT_TRUE(listen_warnings(o).empty());
}

TEST(ServerOptions, AdmissionAndLimitFlags) {
  auto defaults = parse_server_flags({});
  ASSERT_TRUE(defaults.ok());
  const ServiceOptions& d = defaults->options.service;
  EXPECT_GE(d.max_vertices, 320 * 320);  // the memory budget, not this, gates big meshes
  EXPECT_EQ(d.max_memory_bytes, 0);      // 0 = from the cgroup / physical memory
  EXPECT_EQ(d.limits.max_job_duration, 0ms);
  EXPECT_EQ(d.stream_idle_timeout, 60s);

  auto parsed = parse_server_flags({"--max-memory",
                                    "1536M",
                                    "--max-threads-per-job",
                                    "3",
                                    "--max-modes",
                                    "400",
                                    "--max-steps",
                                    "900",
                                    "--max-newton-iterations",
                                    "77",
                                    "--max-design-iterations",
                                    "55",
                                    "--max-faces",
                                    "12345",
                                    "--max-job-seconds",
                                    "90",
                                    "--stream-idle-timeout",
                                    "15s",
                                    "--max-receive-bytes",
                                    "1048576",
                                    "--max-concurrent-streams",
                                    "8",
                                    "--max-rpc-threads",
                                    "16",
                                    "--max-connection-idle",
                                    "5m",
                                    "--max-connection-age",
                                    "2h",
                                    "--max-connection-age-grace",
                                    "90s",
                                    "--max-metadata-bytes",
                                    "4096"});
  ASSERT_TRUE(parsed.ok()) << parsed.status().message();
  const ServiceOptions& s = parsed->options.service;
  EXPECT_EQ(s.max_memory_bytes, std::int64_t{1536} << 20);
  EXPECT_EQ(s.limits.max_threads_per_job, 3);
  EXPECT_EQ(s.limits.max_modes, 400);
  EXPECT_EQ(s.limits.max_steps, 900);
  EXPECT_EQ(s.limits.max_newton_iterations, 77);
  EXPECT_EQ(s.limits.max_design_iterations, 55);
  EXPECT_EQ(s.limits.max_faces, 12345);
  EXPECT_EQ(s.limits.max_job_duration, 90s);
  EXPECT_EQ(s.stream_idle_timeout, 15s);
  EXPECT_EQ(s.max_receive_bytes, 1048576);
  EXPECT_EQ(s.max_concurrent_streams, 8);
  EXPECT_EQ(s.max_rpc_threads, 16);
  EXPECT_EQ(s.max_connection_idle, 5min);
  EXPECT_EQ(s.max_connection_age, 2h);
  EXPECT_EQ(s.max_connection_age_grace, 90s);
  EXPECT_EQ(s.max_metadata_bytes, 4096);
  EXPECT_FALSE(parse_server_flags({"--max-metadata-bytes", "100"}).ok());  // below 1024
  EXPECT_FALSE(parse_server_flags({"--max-connection-idle", "5"}).ok());   // no unit
  EXPECT_EQ(parse_server_flags({"--max-memory", "4G"})->options.service.max_memory_bytes,
            std::int64_t{4} << 30);
  EXPECT_EQ(parse_server_flags({"--max-memory", "2GiB"})->options.service.max_memory_bytes,
            std::int64_t{2} << 30);
  for (const char* bad : {"0", "-1G", "4X", "G", "1.5G"}) {
    auto refused = parse_server_flags({"--max-memory", bad});
    ASSERT_FALSE(refused.ok()) << bad;
    EXPECT_NE(refused.status().message().find("--max-memory"), std::string::npos);
  }
  EXPECT_FALSE(parse_server_flags({"--max-threads-per-job", "0"}).ok());
  EXPECT_FALSE(parse_server_flags({"--max-receive-bytes", "10"}).ok());
  EXPECT_NE(server_usage().find("--max-memory"), std::string::npos);
}

TEST(ServerOptions, TenantMemoryShareIsAFractionOrASize) {
  const auto share = [](const char* value) {
    return parse_server_flags({"--tenant-memory-share", value});
  };
  auto defaults = parse_server_flags({});
  ASSERT_TRUE(defaults.ok());
  EXPECT_EQ(defaults->options.service.tenant_memory_share_fraction, 0.0);
  EXPECT_EQ(defaults->options.service.tenant_memory_share_bytes, 0);
  auto quarter = share("0.25");
  ASSERT_TRUE(quarter.ok()) << quarter.status().message();
  EXPECT_EQ(quarter->options.service.tenant_memory_share_fraction, 0.25);
  EXPECT_EQ(quarter->options.service.tenant_memory_share_bytes, 0);
  EXPECT_EQ(share("1")->options.service.tenant_memory_share_fraction, 1.0);
  auto bytes = share("512M");
  ASSERT_TRUE(bytes.ok()) << bytes.status().message();
  EXPECT_EQ(bytes->options.service.tenant_memory_share_bytes, std::int64_t{512} << 20);
  EXPECT_EQ(bytes->options.service.tenant_memory_share_fraction, 0.0);
  for (const char* bad : {"0", "-0.5", "1.5", "half", "0.5G", ""}) {
    auto refused = share(bad);
    ASSERT_FALSE(refused.ok()) << bad;
    EXPECT_NE(refused.status().message().find("--tenant-memory-share"), std::string::npos) << bad;
  }
}

TEST(ServerOptions, Durations) {
  EXPECT_EQ(*parse_duration("24h"), 24h);
  EXPECT_EQ(*parse_duration("30m"), 30min);
  EXPECT_EQ(*parse_duration("90s"), 90s);
  EXPECT_EQ(*parse_duration("500ms"), 500ms);
  EXPECT_EQ(*parse_duration("0"), 0ms);
  for (const char* bad : {"", "h", "10", "10d", "-5s", "1.5h", "s10"}) {
    EXPECT_FALSE(parse_duration(bad).ok()) << bad;
  }
}

TEST(ServerOptions, BadFlagsSayWhich) {
  const std::pair<std::vector<std::string>, std::string> rows[] = {
      {{"--port", "1"}, "unknown flag \"--port\""},
      {{"--workers"}, "--workers: missing value"},
      {{"--workers", "0"}, "--workers: expected an integer in [1, 1024], got \"0\""},
      {{"--workers", "100000"}, "--workers: expected an integer in [1, 1024], got \"100000\""},
      // gRPC would take 99999 modulo 65536 and serve on port 34463.
      {{"--listen", "127.0.0.1:99999"},
       "--listen: expected HOST:PORT with a port in [0, 65535] (or unix:PATH), got "
       "\"127.0.0.1:99999\""},
      {{"--health-listen", "127.0.0.1:"},
       "--health-listen: expected HOST:PORT with a port in [0, 65535] (or unix:PATH), got "
       "\"127.0.0.1:\""},
      {{"--listen", "localhost"},
       "--listen: expected HOST:PORT with a port in [0, 65535] (or unix:PATH), got \"localhost\""},
      {{"--session-ttl", "9223372036854775807h"},
       "--session-ttl: expected a duration like 24h, 30m, 90s or 500ms, got "
       "\"9223372036854775807h\""},
      {{"--max-sessions", "many"}, "--max-sessions: expected an integer >= 1, got \"many\""},
      {{"--session-ttl", "1d"},
       "--session-ttl: expected a duration like 24h, 30m, 90s or 500ms, got \"1d\""},
      {{"--log-level", "loud"},
       "--log-level: expected trace, debug, info, warn or error, got \"loud\""},
      {{"--tls-cert", "c.pem"}, "--tls-cert and --tls-key must be given together"},
  };
  for (const char* good :
       {"[::1]:0", "0.0.0.0:65535", "unix:/tmp/modalfoldd.sock", "localhost:50051"}) {
    EXPECT_TRUE(parse_server_flags({"--listen", good}).ok()) << good;
  }
  for (const auto& [args, message] : rows) {
    auto parsed = parse_server_flags(args);
    ASSERT_FALSE(parsed.ok()) << message;
    EXPECT_EQ(parsed.status().message(), message);
  }
}

}  // namespace
}  // namespace modalfold::server
