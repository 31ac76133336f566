/// The token is checked before a call's message is read, on every transport the daemon
/// serves: loopback TCP, a unix socket and a reachable address, all plaintext (TLS:
/// service_security_test). Measured on the real daemon: an unauthenticated call carrying a
/// 48 MiB body leaves the daemon's peak resident memory where it was, while the same body
/// with a valid token (the control) is received and parsed, and shows in it.

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "grpc/health/v1/health.grpc.pb.h"
#include "tests/server/daemon_process.h"
#include "tests/server/test_server.h"

namespace modalfold::server {
namespace {

using namespace std::chrono_literals;
using testing::context;

constexpr std::size_t kBodyBytes = 48 << 20;
constexpr int kUnauthenticatedReceiveLimit = 64 << 20;
/// What an unauthenticated call may add to the daemon's peak RSS: the transport buffers at
/// most one HTTP/2 stream window (64 KiB) of the body; the rest is the allocator's noise.
constexpr std::int64_t kAllowedGrowth = 8 << 20;

v1::CreateSessionRequest big_request() {
  v1::CreateSessionRequest request;
  *request.mutable_scene() = testing::small_scene();
  auto* vertices =
      request.mutable_scene()->mutable_mesh()->mutable_inline_mesh()->mutable_vertices();
  vertices->Resize(static_cast<int>(kBodyBytes / sizeof(double)), 0.0);
  return request;
}

grpc::Status create_session_with(const std::string& target, const v1::CreateSessionRequest& request,
                                 const char* authorization) {
  grpc::ChannelArguments args;
  args.SetMaxSendMessageSize(kUnauthenticatedReceiveLimit);
  auto stub = v1::ModalFold::NewStub(
      grpc::CreateCustomChannel(target, grpc::InsecureChannelCredentials(), args));
  auto ctx = context(30s);
  if (authorization != nullptr) ctx->AddMetadata("authorization", authorization);
  v1::Session session;
  return stub->CreateSession(ctx.get(), request, &session);
}

TEST(AuthBeforeBody, OverPlaintextAnUnauthenticatedBodyIsNeitherReadNorParsed) {
  testing::TempDir dir;
  std::ofstream(dir.path() / "tenants") << "alice alice-secret\n";
  const v1::CreateSessionRequest big = big_request();
  ASSERT_GE(big.ByteSizeLong(), kBodyBytes);
  const std::string unix_socket = "unix:" + (dir.path() / "modalfoldd.sock").string();
  // Loopback TCP, a unix socket, and an address other hosts reach (plaintext with a token
  // starts there with a warning).
  int run = 0;
  for (const std::string& listen :
       {std::string("127.0.0.1:0"), unix_socket, std::string("0.0.0.0:0")}) {
    SCOPED_TRACE(listen);
    const std::filesystem::path log = dir.path() / ("daemon" + std::to_string(++run) + ".log");
    testing::Daemon daemon({"--listen", listen, "--auth-tokens", (dir.path() / "tenants").string(),
                            "--max-receive-bytes", std::to_string(kUnauthenticatedReceiveLimit)},
                           log);
    ASSERT_NE(daemon.port(), 0) << testing::text_of(log);
    const std::string target = listen == unix_socket ? unix_socket : daemon.target();
    // Warm up the daemon's connection handling with a small call first.
    EXPECT_EQ(create_session_with(target, v1::CreateSessionRequest(), "Bearer wrong").error_code(),
              grpc::StatusCode::UNAUTHENTICATED);
    const std::int64_t before = testing::peak_rss_bytes(daemon.pid());
    ASSERT_GT(before, 0);
    for (const char* authorization :
         {static_cast<const char*>(nullptr), "Bearer wrong", "alice-secret"}) {
      const grpc::Status status = create_session_with(target, big, authorization);
      EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAUTHENTICATED) << status.error_message();
    }
    const std::int64_t unauthenticated = testing::peak_rss_bytes(daemon.pid());
    EXPECT_LT(unauthenticated - before, kAllowedGrowth)
        << "peak RSS " << before << " -> " << unauthenticated << " bytes";
    // The control: with the token the body is received and parsed (then refused: its 6M
    // vertices exceed --max-vertices), and the peak shows it.
    const grpc::Status authenticated = create_session_with(target, big, "Bearer alice-secret");
    EXPECT_EQ(authenticated.error_code(), grpc::StatusCode::INVALID_ARGUMENT)
        << authenticated.error_message();
    EXPECT_GT(testing::peak_rss_bytes(daemon.pid()) - unauthenticated,
              static_cast<std::int64_t>(kBodyBytes))
        << "the measurement cannot tell a parsed body";
  }
}

TEST(AuthBeforeBody, TheDaemonsHealthPortRefusesALargeRequestAndAnswersProbes) {
  testing::TempDir dir;
  std::ofstream(dir.path() / "tenants") << "alice alice-secret\n";
  const std::filesystem::path log = dir.path() / "daemon.log";
  testing::Daemon daemon({"--listen", "127.0.0.1:0", "--health-listen", "127.0.0.1:0",
                          "--auth-tokens", (dir.path() / "tenants").string()},
                         log);
  ASSERT_NE(daemon.health_port(), 0) << testing::text_of(log);
  grpc::ChannelArguments args;
  args.SetMaxSendMessageSize(kUnauthenticatedReceiveLimit);
  auto health = grpc::health::v1::Health::NewStub(
      grpc::CreateCustomChannel("127.0.0.1:" + std::to_string(daemon.health_port()),
                                grpc::InsecureChannelCredentials(), args));
  const auto check = [&](const std::string& service) {
    grpc::health::v1::HealthCheckRequest request;
    request.set_service(service);
    grpc::health::v1::HealthCheckResponse response;
    const grpc::Status status = health->Check(context(30s).get(), request, &response);
    return std::pair{status, response.status()};
  };
  const auto [normal, serving] = check("");
  ASSERT_TRUE(normal.ok()) << normal.error_message();
  EXPECT_EQ(serving, grpc::health::v1::HealthCheckResponse::SERVING);
  // Refused before it is parsed: past the health port guard's limit, its connection is
  // closed once its first 16 KiB have passed (server/health_port_guard.h; a request only a
  // little too large is gRPC's RESOURCE_EXHAUSTED, tests/server/service_security_test.cpp).
  const auto [big, unused] = check(std::string(kBodyBytes, 'x'));
  EXPECT_EQ(big.error_code(), grpc::StatusCode::UNAVAILABLE) << big.error_message();
  const auto [after, still_serving] = check("modalfold.v1.ModalFold");
  ASSERT_TRUE(after.ok()) << after.error_message();
  EXPECT_EQ(still_serving, grpc::health::v1::HealthCheckResponse::SERVING);
}

}  // namespace
}  // namespace modalfold::server
