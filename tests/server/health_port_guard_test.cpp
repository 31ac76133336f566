/// HealthPortGuard in front of a health server configured as the daemon's (grpc_limits.h):
/// probes pass, gRPC's own receive limit still answers a request a little too large, a
/// request past the guard's limits has its connection closed at the frame that exceeds them
/// (seen on a raw socket: no byte of that frame's payload is needed), a unix socket serves,
/// and connections past the cap are closed at accept until others end.

#include "server/health_port_guard.h"

#include <arpa/inet.h>
#include <grpcpp/generic/async_generic_service.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <string>

#include "grpc/health/v1/health.grpc.pb.h"
#include "server/grpc_limits.h"
#include "tests/server/test_server.h"
#include "tests/server/test_support.h"

namespace modalfold::server {
namespace {

using namespace std::chrono_literals;
using grpc::health::v1::HealthCheckRequest;
using grpc::health::v1::HealthCheckResponse;

/// How long a raw socket waits for the guard or the server to act (scaled).
constexpr std::chrono::milliseconds kSocketWait{5000};
/// How long a connection must stay quiet to count as left open: not scaled, since it waits
/// for nothing, and well inside the server's keepalive time (2 min), after which it pings a
/// raw client that never answers and closes the connection.
constexpr std::chrono::milliseconds kQuietWindow{2000};

/// A channel of its own (its own connection) that may send large requests.
std::unique_ptr<grpc::health::v1::Health::Stub> guarded_health_stub(const std::string& target) {
  grpc::ChannelArguments args;
  args.SetMaxSendMessageSize(64 << 20);
  args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
  return grpc::health::v1::Health::NewStub(
      grpc::CreateCustomChannel(target, grpc::InsecureChannelCredentials(), args));
}

grpc::Status check_through_guard(grpc::health::v1::Health::Stub& stub, const std::string& service) {
  HealthCheckRequest request;
  request.set_service(service);
  HealthCheckResponse response;
  return stub.Check(testing::context(30s).get(), request, &response);
}

/// A connected TCP socket to 127.0.0.1:port, or -1.
int connect_raw(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

/// What a raw socket's peer does first: sends bytes (gRPC's SETTINGS: the connection reached
/// the server), closes, or neither within kSocketWait.
enum class Peer { kSentBytes, kClosed, kSilent };

/// Waits up to `wait` for the next thing the peer does; with `until_closed`, reads past any
/// bytes.
Peer next_from_peer(int fd, bool until_closed,
                    std::chrono::milliseconds wait = modalfold::testing::scaled(kSocketWait)) {
  const auto end = std::chrono::steady_clock::now() + wait;
  char buffer[4096];
  while (std::chrono::steady_clock::now() < end) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) continue;
    if (::recv(fd, buffer, sizeof buffer, 0) <= 0) return Peer::kClosed;
    if (!until_closed) return Peer::kSentBytes;
  }
  return Peer::kSilent;
}

class HealthPortGuardTest : public ::testing::Test {
 protected:
  void SetUp() override {
    grpc::EnableDefaultHealthCheckService(true);
    grpc::ServerBuilder builder;
    builder.RegisterCallbackGenericService(&unmatched_);
    apply_grpc_limits(health_port_limits(), builder);
    server_ = builder.BuildAndStart();
    ASSERT_NE(server_, nullptr);
  }
  void TearDown() override {
    guard_.reset();
    if (server_) server_->Shutdown(std::chrono::system_clock::now());
  }
  void start_guard(const std::string& address, const HealthGuardLimits& limits) {
    auto guard = HealthPortGuard::start(address, *server_, limits);
    ASSERT_TRUE(guard.ok()) << guard.status().message();
    guard_ = std::move(guard).value();
  }
  std::string target() const { return "127.0.0.1:" + std::to_string(guard_->port()); }

  grpc::CallbackGenericService unmatched_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<HealthPortGuard> guard_;
};

TEST_F(HealthPortGuardTest, ProbesPassAndRequestsPastEachLimitAreRefused) {
  start_guard("127.0.0.1:0", health_guard_limits());
  ASSERT_NE(guard_->port(), 0);
  auto probe = guarded_health_stub(target());
  EXPECT_TRUE(check_through_guard(*probe, "").ok());
  // Past gRPC's receive limit but within the guard's: gRPC refuses it, unparsed.
  EXPECT_EQ(check_through_guard(*probe, std::string(kHealthMaxReceiveBytes + 1, 'x')).error_code(),
            grpc::StatusCode::RESOURCE_EXHAUSTED);
  // Past the guard's: its connection is closed before gRPC holds more of it.
  auto flooding = guarded_health_stub(target());
  EXPECT_EQ(check_through_guard(*flooding, std::string(1 << 20, 'x')).error_code(),
            grpc::StatusCode::UNAVAILABLE);
  EXPECT_TRUE(check_through_guard(*probe, "").ok());
  EXPECT_TRUE(check_through_guard(*guarded_health_stub(target()), "").ok());
}

/// A frame's 9-byte header.
std::string frame_header(std::size_t length, std::uint8_t type, std::uint8_t flags,
                         std::uint32_t stream) {
  return {static_cast<char>(length >> 16), static_cast<char>(length >> 8),
          static_cast<char>(length),       static_cast<char>(type),
          static_cast<char>(flags),        static_cast<char>(stream >> 24),
          static_cast<char>(stream >> 16), static_cast<char>(stream >> 8),
          static_cast<char>(stream)};
}

/// A Check call's header block in HPACK without Huffman coding or indexing (RFC 7541): the
/// static table's :method POST and :scheme http, then :path, :authority, content-type and te.
std::string check_call_headers() {
  const auto literal = [](std::string name_or_index, const std::string& value) {
    return name_or_index + static_cast<char>(value.size()) + value;
  };
  return std::string("\x83\x86") + literal("\x04", "/grpc.health.v1.Health/Check") +
         literal("\x01", "x") + literal(std::string("\x0f\x10"), "application/grpc") +
         literal(std::string("\x00\x02te", 4), "trailers");
}

/// Over a raw connection to `port`: a well-formed Check call whose message announces 1,000
/// bytes, 50 of them in one DATA frame; once it has reached gRPC (its first bytes back), the
/// header alone of a 60-byte DATA frame: 110 bytes of body announced. What the peer does
/// then within `wait`, reading past any bytes: gRPC alone would wait for the rest.
Peer after_a_partial_call(int port, std::chrono::milliseconds wait) {
  const int fd = connect_raw(port);
  if (fd < 0) return Peer::kClosed;
  const std::string headers = check_call_headers();
  std::string message(50, 'x');
  message.replace(0, 5, std::string("\x00\x00\x00\x03\xe8", 5));
  const std::string call = std::string("PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n") +
                           frame_header(0, 0x4, 0, 0) + frame_header(headers.size(), 0x1, 0x4, 1) +
                           headers + frame_header(message.size(), 0x0, 0, 1) + message;
  const std::string past = frame_header(60, 0x0, 0, 1);
  Peer peer = Peer::kClosed;
  if (::send(fd, call.data(), call.size(), MSG_NOSIGNAL) == static_cast<ssize_t>(call.size()) &&
      next_from_peer(fd, false) == Peer::kSentBytes &&
      ::send(fd, past.data(), past.size(), MSG_NOSIGNAL) == static_cast<ssize_t>(past.size())) {
    peer = next_from_peer(fd, true, wait);
  }
  ::close(fd);
  return peer;
}

TEST_F(HealthPortGuardTest, AFrameHeaderPastTheLimitClosesTheConnectionWithoutItsPayload) {
  HealthGuardLimits limits = health_guard_limits();
  limits.request.max_body_bytes = 100;
  start_guard("127.0.0.1:0", limits);
  EXPECT_EQ(after_a_partial_call(guard_->port(), modalfold::testing::scaled(kSocketWait)),
            Peer::kClosed);
}

/// The control for the test above: within the limit the same call stays open.
TEST_F(HealthPortGuardTest, TheSameCallWithinTheLimitStaysOpen) {
  start_guard("127.0.0.1:0", health_guard_limits());
  EXPECT_EQ(after_a_partial_call(guard_->port(), kQuietWindow), Peer::kSilent);
}

TEST_F(HealthPortGuardTest, AUnixSocketServesHealth) {
  testing::TempDir dir;
  const std::string path = (dir.path() / "health.sock").string();
  start_guard("unix:" + path, health_guard_limits());
  EXPECT_EQ(guard_->port(), 0);
  EXPECT_TRUE(check_through_guard(*guarded_health_stub("unix:" + path), "").ok());
}

TEST_F(HealthPortGuardTest, ConnectionsPastTheCapAreClosedAtAcceptUntilOthersEnd) {
  HealthGuardLimits limits = health_guard_limits();
  limits.max_connections = 1;
  start_guard("127.0.0.1:0", limits);
  const int first = connect_raw(guard_->port());
  ASSERT_GE(first, 0);
  // The first is relayed: gRPC's SETTINGS arrive. The second is closed without a byte.
  EXPECT_EQ(next_from_peer(first, false), Peer::kSentBytes);
  const int second = connect_raw(guard_->port());
  ASSERT_GE(second, 0);
  EXPECT_EQ(next_from_peer(second, false), Peer::kClosed);
  ::close(second);
  ::close(first);
  EXPECT_TRUE(testing::eventually(
      [&] { return check_through_guard(*guarded_health_stub(target()), "").ok(); }, 10s));
}

TEST_F(HealthPortGuardTest, AnAddressThatCannotBeBoundIsAClearError) {
  auto guard = HealthPortGuard::start("192.0.2.1:1", *server_, health_guard_limits());
  ASSERT_FALSE(guard.ok());
  EXPECT_EQ(guard.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(guard.status().message().find("192.0.2.1:1"), std::string::npos);
}

}  // namespace
}  // namespace modalfold::server
