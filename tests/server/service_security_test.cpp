// Bearer-token authentication and TLS, accepted and rejected; the daemon's flags and its
// graceful exit on SIGTERM.

#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <fstream>

#include "grpc/health/v1/health.grpc.pb.h"
#include "test_server.h"

namespace modalfold::server {
namespace {

using namespace std::chrono_literals;
using testing::context;

grpc::Status list_sessions(v1::ModalFold::Stub& stub, const char* authorization,
                           std::chrono::milliseconds timeout = 5s) {
  auto ctx = context(timeout);
  if (authorization != nullptr) ctx->AddMetadata("authorization", authorization);
  v1::ListSessionsResponse response;
  return stub.ListSessions(ctx.get(), {}, &response);
}

/// Health on the service's own port needs the token too (probes without one use
/// --health-listen): refused without `authorization`, answered with it; the status answered.
grpc::health::v1::HealthCheckResponse::ServingStatus health_with_token_only(
    const std::shared_ptr<grpc::Channel>& channel, const std::string& authorization) {
  auto health = grpc::health::v1::Health::NewStub(channel);
  grpc::health::v1::HealthCheckResponse response;
  EXPECT_EQ(health->Check(context().get(), {}, &response).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  auto with_token = context();
  with_token->AddMetadata("authorization", authorization);
  EXPECT_TRUE(health->Check(with_token.get(), {}, &response).ok());
  return response.status();
}

TEST(ServiceSecurity, BearerToken) {
  testing::TempDir dir;
  std::ofstream(dir.path() / "token") << "correct-horse\n";
  ServerOptions options = testing::test_options();
  options.service.auth_token_file = (dir.path() / "token").string();
  auto server = testing::TestServer::start(options);
  ASSERT_NE(server, nullptr);
  auto stub = server->stub();
  EXPECT_TRUE(list_sessions(*stub, "Bearer correct-horse").ok());
  const grpc::Status missing = list_sessions(*stub, nullptr);
  EXPECT_EQ(missing.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_NE(missing.error_message().find("authorization"), std::string::npos);
  EXPECT_EQ(list_sessions(*stub, "Bearer correct-horsE").error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(list_sessions(*stub, "correct-horse").error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(list_sessions(*stub, "Bearer ").error_code(), grpc::StatusCode::UNAUTHENTICATED);
  // Streaming calls are checked too.
  v1::ComputeModesRequest modes;
  modes.set_session_id("x");
  modes.set_count(1);
  auto ctx = context();
  EXPECT_EQ(testing::read_all(*stub->ComputeModes(ctx.get(), modes)).status.error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(health_with_token_only(server->channel(), "Bearer correct-horse"),
            grpc::health::v1::HealthCheckResponse::SERVING);
}

grpc::Status check_health(grpc::health::v1::Health::Stub& health, const std::string& service,
                          grpc::health::v1::HealthCheckResponse* response) {
  grpc::health::v1::HealthCheckRequest request;
  request.set_service(service);
  return health.Check(context().get(), request, response);
}

TEST(ServiceSecurity, TheHealthPortServesHealthAloneWithoutATokenAndOnlySmallRequests) {
  testing::TempDir dir;
  std::ofstream(dir.path() / "tenants") << "alice alice-secret\n";
  ServerOptions options = testing::test_options();
  options.service.auth_tokens_file = (dir.path() / "tenants").string();
  options.health_listen = "127.0.0.1:0";
  auto server = testing::TestServer::start(options);
  ASSERT_NE(server, nullptr);
  ASSERT_NE(server->server().health_port(), 0);
  ASSERT_NE(server->server().health_port(), server->server().port());
  grpc::ChannelArguments args;
  args.SetMaxSendMessageSize(1 << 20);
  auto channel =
      grpc::CreateCustomChannel("127.0.0.1:" + std::to_string(server->server().health_port()),
                                grpc::InsecureChannelCredentials(), args);
  auto health = grpc::health::v1::Health::NewStub(channel);
  // A probe needs no token there...
  grpc::health::v1::HealthCheckResponse response;
  for (const std::string service : {"", "modalfold.v1.ModalFold"}) {
    ASSERT_TRUE(check_health(*health, service, &response).ok()) << service;
    EXPECT_EQ(response.status(), grpc::health::v1::HealthCheckResponse::SERVING) << service;
  }
  // ...but a request beyond the port's small limit is refused before it is parsed,
  const grpc::Status big =
      check_health(*health, std::string(kHealthMaxReceiveBytes + 1, 'x'), &response);
  EXPECT_EQ(big.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << big.error_message();
  // and nothing but health is served: not ModalFold, even with a token.
  auto stub = v1::ModalFold::NewStub(channel);
  EXPECT_EQ(list_sessions(*stub, "Bearer alice-secret").error_code(),
            grpc::StatusCode::UNIMPLEMENTED);
  // The drain shows there as on the main port.
  server->server().begin_drain();
  ASSERT_TRUE(check_health(*health, "", &response).ok());
  EXPECT_EQ(response.status(), grpc::health::v1::HealthCheckResponse::NOT_SERVING);
}

TEST(ServiceSecurity, AHealthPortThatCannotBeBoundRefusesToStart) {
  ServerOptions options = testing::test_options();
  options.health_listen = "192.0.2.1:1";  // TEST-NET-1: no local interface has it
  auto started = ModalFoldServer::BuildAndStart(options);
  ASSERT_FALSE(started.ok());
  EXPECT_NE(started.status().message().find("--health-listen"), std::string::npos)
      << started.status().to_string();
}

/// A loopback TCP listener on `port` (0: any; SO_REUSEADDR, as the guard's listeners): its
/// descriptor, with the port bound in `bound` (0 if it could not be bound; the caller closes
/// the descriptor either way).
int listen_on_loopback(int port, int& bound) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof addr;
  bound = 0;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 && ::listen(fd, 1) == 0 &&
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &length) == 0) {
    bound = ntohs(addr.sin_port);
  }
  return fd;
}

/// Binds loopback TCP `port` (0: any) and closes it again: the port bound, or 0 if it could
/// not be.
int bind_loopback_briefly(int port) {
  int bound = 0;
  ::close(listen_on_loopback(port, bound));
  return bound;
}

TEST(ServiceSecurity, AHealthPortInUseRefusesToStartSayingWhy) {
  int busy_port = 0;
  const int busy = listen_on_loopback(0, busy_port);
  ASSERT_NE(busy_port, 0);
  ServerOptions options = testing::test_options();
  options.health_listen = "127.0.0.1:" + std::to_string(busy_port);
  auto started = ModalFoldServer::BuildAndStart(options);
  ::close(busy);
  ASSERT_FALSE(started.ok());
  const std::string message = started.status().message();
  EXPECT_EQ(message.rfind("--health-listen: ", 0), 0u) << message;
  EXPECT_NE(message.find(options.health_listen), std::string::npos) << message;
  // The socket call's own reason, not only that listening failed.
  EXPECT_NE(message.find(std::strerror(EADDRINUSE)), std::string::npos) << message;
}

TEST(ServiceSecurity, AMainPortThatCannotBeBoundRefusesToStartAndLeavesTheHealthPortFree) {
  const int health_port = bind_loopback_briefly(0);
  ASSERT_NE(health_port, 0);
  ServerOptions options = testing::test_options();
  options.listen = "192.0.2.1:1";  // TEST-NET-1: no local interface has it
  options.health_listen = "127.0.0.1:" + std::to_string(health_port);
  auto started = ModalFoldServer::BuildAndStart(options);
  ASSERT_FALSE(started.ok());
  EXPECT_NE(started.status().message().find("--listen"), std::string::npos)
      << started.status().to_string();
  // The health port's guard, started before the failure was known, is gone with its listener.
  EXPECT_EQ(bind_loopback_briefly(health_port), health_port);
}

/// A big CreateSession: a mesh of `bytes` of coordinates.
v1::CreateSessionRequest oversized_request(std::size_t bytes) {
  v1::CreateSessionRequest request;
  *request.mutable_scene() = testing::small_scene();
  auto* vertices =
      request.mutable_scene()->mutable_mesh()->mutable_inline_mesh()->mutable_vertices();
  vertices->Resize(static_cast<int>(bytes / sizeof(double)), 0.0);
  return request;
}

TEST(ServiceSecurity, MissingTokenFileRefusesToStart) {
  ServerOptions options = testing::test_options();
  options.service.auth_token_file = "/nonexistent/token";
  auto started = ModalFoldServer::BuildAndStart(options);
  EXPECT_FALSE(started.ok());
}

/// A self-signed certificate for localhost / 127.0.0.1, made by openssl in `dir`.
bool make_certificate(const testing::TempDir& dir, const std::string& name) {
  const std::string command = std::string(MODALFOLD_OPENSSL) +
                              " req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=localhost"
                              " -addext subjectAltName=DNS:localhost,IP:127.0.0.1 -keyout " +
                              (dir.path() / (name + ".key")).string() + " -out " +
                              (dir.path() / (name + ".crt")).string() + " 2>/dev/null";
  return std::system(command.c_str()) == 0;
}

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(ServiceSecurity, Tls) {
  if (std::string(MODALFOLD_OPENSSL).empty()) GTEST_SKIP() << "openssl not found";
  testing::TempDir dir;
  ASSERT_TRUE(make_certificate(dir, "server"));
  ASSERT_TRUE(make_certificate(dir, "stranger"));
  ServerOptions options = testing::test_options();
  options.tls_cert_file = (dir.path() / "server.crt").string();
  options.tls_key_file = (dir.path() / "server.key").string();
  auto started = ModalFoldServer::BuildAndStart(options);
  ASSERT_TRUE(started.ok()) << started.status().to_string();
  const std::string target = "127.0.0.1:" + std::to_string((*started)->port());

  const auto stub_with = [&](const std::string& root) {
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = root;
    grpc::ChannelArguments args;
    args.SetSslTargetNameOverride("localhost");
    return v1::ModalFold::NewStub(
        grpc::CreateCustomChannel(target, grpc::SslCredentials(ssl), args));
  };
  EXPECT_TRUE(list_sessions(*stub_with(slurp(dir.path() / "server.crt")), nullptr).ok());
  // A client that trusts another certificate, and a plaintext client, are both refused.
  EXPECT_EQ(list_sessions(*stub_with(slurp(dir.path() / "stranger.crt")), nullptr, 2s).error_code(),
            grpc::StatusCode::UNAVAILABLE);
  auto plaintext =
      v1::ModalFold::NewStub(grpc::CreateChannel(target, grpc::InsecureChannelCredentials()));
  EXPECT_EQ(list_sessions(*plaintext, nullptr, 2s).error_code(), grpc::StatusCode::UNAVAILABLE);

  ServerOptions broken = options;
  broken.tls_key_file = (dir.path() / "missing.key").string();
  EXPECT_FALSE(ModalFoldServer::BuildAndStart(broken).ok());
}

TEST(ServiceSecurity, OverTlsTheTokenIsCheckedBeforeTheMessageIsRead) {
  if (std::string(MODALFOLD_OPENSSL).empty()) GTEST_SKIP() << "openssl not found";
  testing::TempDir dir;
  ASSERT_TRUE(make_certificate(dir, "server"));
  std::ofstream(dir.path() / "tenants") << "alice alice-secret\n";
  ServerOptions options = testing::test_options();
  options.tls_cert_file = (dir.path() / "server.crt").string();
  options.tls_key_file = (dir.path() / "server.key").string();
  options.service.auth_tokens_file = (dir.path() / "tenants").string();
  constexpr int kLimit = 1 << 20;
  options.service.max_receive_bytes = kLimit;  // --max-receive-bytes
  auto started = ModalFoldServer::BuildAndStart(options);
  ASSERT_TRUE(started.ok()) << started.status().to_string();
  grpc::SslCredentialsOptions ssl;
  ssl.pem_root_certs = slurp(dir.path() / "server.crt");
  grpc::ChannelArguments args;
  args.SetSslTargetNameOverride("localhost");
  args.SetMaxSendMessageSize(4 * kLimit);
  auto channel = grpc::CreateCustomChannel("127.0.0.1:" + std::to_string((*started)->port()),
                                           grpc::SslCredentials(ssl), args);
  auto stub = v1::ModalFold::NewStub(channel);
  // Twice the receive limit: a server that read the message first would answer
  // RESOURCE_EXHAUSTED; the token check answers first.
  const v1::CreateSessionRequest big = oversized_request(2 * kLimit);
  for (const char* authorization : {static_cast<const char*>(nullptr), "Bearer wrong"}) {
    auto ctx = context();
    if (authorization != nullptr) ctx->AddMetadata("authorization", authorization);
    v1::Session session;
    const grpc::Status status = stub->CreateSession(ctx.get(), big, &session);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAUTHENTICATED) << status.error_message();
  }
  // With the token the same call reaches the limit; small calls work; health needs the token
  // here too.
  auto ctx = context();
  ctx->AddMetadata("authorization", "Bearer alice-secret");
  v1::Session session;
  EXPECT_EQ(stub->CreateSession(ctx.get(), big, &session).error_code(),
            grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_TRUE(list_sessions(*stub, "Bearer alice-secret").ok());
  EXPECT_EQ(health_with_token_only(channel, "Bearer alice-secret"),
            grpc::health::v1::HealthCheckResponse::SERVING);
}

TEST(ServiceSecurity, TenantsFileErrorsRefuseToStart) {
  testing::TempDir dir;
  std::ofstream(dir.path() / "dup") << "alice one\nalice two\n";
  ServerOptions options = testing::test_options();
  options.service.auth_tokens_file = (dir.path() / "dup").string();
  auto started = ModalFoldServer::BuildAndStart(options);
  ASSERT_FALSE(started.ok());
  EXPECT_NE(started.status().message().find("line 2"), std::string::npos)
      << started.status().message();
  // Quotas of a tenant's own: each bad field stops the start, naming the line and the field.
  const std::vector<std::pair<std::string, std::string>> bad_lines = {
      {"bob b-token sessions=-1", "sessions: expected a whole number >= 0"},
      {"bob b-token sessions=two", "sessions: expected a whole number >= 0"},
      {"bob b-token memory-share=1.5", "memory-share: expected a fraction of --max-memory"},
      {"bob b-token memory-share=0", "memory-share: a fraction must be in (0, 1]"},
      {"bob b-token cpu=4", "unknown field \"cpu=4\""},
      {"bob b-token sessions", "unknown field \"sessions\""},
      {"bob b-token computations=1 computations=2", "computations is given twice"},
      {"bob", "expected \"tenant-name token [sessions=N]"},
  };
  for (const auto& [line, error] : bad_lines) {
    std::ofstream(dir.path() / "quotas")
        << "# tenants\nalice a-token queued-jobs=2 memory-share=0.5\n"
        << line << "\n";
    options.service.auth_tokens_file = (dir.path() / "quotas").string();
    auto refused = ModalFoldServer::BuildAndStart(options);
    ASSERT_FALSE(refused.ok()) << line;
    EXPECT_EQ(refused.status().code(), StatusCode::kInvalidArgument) << line;
    EXPECT_NE(refused.status().message().find("line 3: " + error), std::string::npos)
        << line << ": " << refused.status().message();
  }
}

/// Runs the daemon with `args`; returns its exit status and stderr.
std::pair<int, std::string> run_daemon(const std::vector<std::string>& args,
                                       std::chrono::milliseconds sigterm_after = 0ms) {
  int err[2];
  EXPECT_EQ(::pipe(err), 0);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(err[1], STDERR_FILENO);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, STDOUT_FILENO);
    std::vector<char*> argv{const_cast<char*>(MODALFOLDD_PATH)};
    for (const auto& arg : args) argv.push_back(const_cast<char*>(arg.c_str()));
    argv.push_back(nullptr);
    ::execv(MODALFOLDD_PATH, argv.data());
    ::_exit(127);
  }
  ::close(err[1]);
  if (sigterm_after.count() > 0) {
    std::this_thread::sleep_for(sigterm_after);
    ::kill(pid, SIGTERM);
  }
  std::string output;
  char buffer[4096];
  for (ssize_t n; (n = ::read(err[0], buffer, sizeof buffer)) > 0;) output.append(buffer, n);
  ::close(err[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

TEST(Daemon, BadFlagExitsTwoWithOneLine) {
  const auto [code, output] = run_daemon({"--workers", "zero"});
  EXPECT_EQ(code, 2);
  EXPECT_EQ(output,
            "modalfoldd: --workers: expected an integer in [1, 1024], got \"zero\" (see --help)\n");
  EXPECT_EQ(run_daemon({"--help"}).first, 0);
}

TEST(Daemon, NonLoopbackPlaintextWithoutATokenRefusesToStart) {
  const auto [code, output] = run_daemon({"--listen", "0.0.0.0:0"});
  EXPECT_EQ(code, 2);
  EXPECT_EQ(std::count(output.begin(), output.end(), '\n'), 1) << output;
  EXPECT_EQ(output.rfind("modalfoldd: --listen 0.0.0.0:0: other hosts can connect and no token is "
                         "configured",
                         0),
            0u)
      << output;
  EXPECT_NE(output.find("--insecure"), std::string::npos) << output;
  // The library refuses the same options.
  ServerOptions options = testing::test_options();
  options.listen = "0.0.0.0:0";
  EXPECT_EQ(ModalFoldServer::BuildAndStart(options).status().code(),
            StatusCode::kFailedPrecondition);
}

TEST(Daemon, InsecureStartsWithAWarningAndPlaintextTokensWarn) {
  {
    const auto [code, output] = run_daemon({"--listen", "0.0.0.0:0", "--insecure"}, 700ms);
    EXPECT_EQ(code, 0) << output;
    EXPECT_NE(output.find("modalfoldd serving"), std::string::npos) << output;
    EXPECT_NE(output.find("--insecure: serving 0.0.0.0:0 without authentication"),
              std::string::npos)
        << output;
  }
  testing::TempDir dir;
  std::ofstream(dir.path() / "token") << "t0k3n\n";
  const auto [code, output] = run_daemon(
      {"--listen", "0.0.0.0:0", "--auth-token-file", (dir.path() / "token").string()}, 700ms);
  EXPECT_EQ(code, 0) << output;
  EXPECT_NE(output.find("bearer tokens reach 0.0.0.0:0 in plaintext"), std::string::npos) << output;
  // Loopback needs neither.
  const auto [loopback_code, loopback] = run_daemon({"--listen", "127.0.0.1:0"}, 700ms);
  EXPECT_EQ(loopback_code, 0) << loopback;
  EXPECT_EQ(loopback.find(" warning "), std::string::npos) << loopback;
}

TEST(Daemon, SigtermShutsDownGracefully) {
  testing::TempDir dir;
  const auto [code, output] =
      run_daemon({"--listen", "127.0.0.1:0", "--data-dir", dir.str(), "--workers", "1"}, 700ms);
  EXPECT_EQ(code, 0) << output;
  EXPECT_NE(output.find("modalfoldd serving"), std::string::npos) << output;
  EXPECT_NE(output.find("modalfoldd stopped"), std::string::npos) << output;
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "sessions"));
}

}  // namespace
}  // namespace modalfold::server
