/// The main port's connection limits are applied by gRPC (grpc_limits.h): a call's headers
/// over --max-metadata-bytes are refused, and a connection idle for --max-connection-idle or
/// older than --max-connection-age is closed (the client's channel falls back to IDLE).

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <string>
#include <thread>

#include "grpc/health/v1/health.grpc.pb.h"
#include "server/grpc_limits.h"
#include "tests/server/test_server.h"

namespace modalfold::server {
namespace {

using namespace std::chrono_literals;
using modalfold::testing::scaled;

/// The smallest header limit --max-metadata-bytes takes, and a header twice that size (under
/// the default 8 KiB).
constexpr int kSmallMetadataLimit = 1024;
constexpr std::size_t kLargeHeaderBytes = 2 * kSmallMetadataLimit;
/// Connection times short enough for a test, long enough for a call to finish within them.
constexpr std::chrono::milliseconds kShortConnectionTime{300};

grpc::Status health_with_header(const std::shared_ptr<grpc::Channel>& channel,
                                std::size_t header_bytes = 0) {
  auto stub = grpc::health::v1::Health::NewStub(channel);
  auto ctx = testing::context(10s);
  if (header_bytes > 0) ctx->AddMetadata("x-padding", std::string(header_bytes, 'p'));
  grpc::health::v1::HealthCheckRequest request;
  grpc::health::v1::HealthCheckResponse response;
  return stub->Check(ctx.get(), request, &response);
}

/// Whether the channel's connection is closed (the channel IDLE) within `timeout`.
bool connection_closed_within(grpc::Channel& channel, std::chrono::milliseconds timeout) {
  return testing::eventually([&] { return channel.GetState(false) == GRPC_CHANNEL_IDLE; }, timeout);
}

TEST(MainPortLimits, TheFlagsReachTheMainPortsLimits) {
  ServiceOptions s;
  s.max_connection_idle = 7s;
  s.max_connection_age = 11s;
  s.max_connection_age_grace = 13s;
  s.max_metadata_bytes = 4096;
  const GrpcServerLimits limits = main_port_limits(s, std::int64_t{1} << 30);
  EXPECT_EQ(limits.max_connection_idle, 7s);
  EXPECT_EQ(limits.max_connection_age, 11s);
  EXPECT_EQ(limits.max_connection_age_grace, 13s);
  EXPECT_EQ(limits.max_metadata_bytes, 4096);
  // Each has a default: none is left to gRPC's unbounded one.
  const GrpcServerLimits defaults = main_port_limits(ServiceOptions{}, std::int64_t{1} << 30);
  EXPECT_GT(defaults.max_connection_idle.count(), 0);
  EXPECT_GT(defaults.max_connection_age.count(), 0);
  EXPECT_GT(defaults.max_connection_age_grace.count(), 0);
  EXPECT_GT(defaults.max_metadata_bytes, 0);
}

TEST(MainPortLimits, HeadersOverTheLimitAreRefused) {
  ServerOptions options = testing::test_options();
  options.service.max_metadata_bytes = kSmallMetadataLimit;
  auto server = testing::TestServer::start(options);
  ASSERT_NE(server, nullptr);
  EXPECT_TRUE(health_with_header(server->channel()).ok());
  const grpc::Status refused = health_with_header(server->channel(), kLargeHeaderBytes);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << refused.error_message();
  EXPECT_NE(refused.error_message().find("metadata size exceeds limit"), std::string::npos)
      << refused.error_message();
  // gRPC may close the connection the call came on (which channels to the same target share
  // by default); the server serves the next one.
  grpc::ChannelArguments own_connection;
  own_connection.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
  const auto fresh = grpc::CreateCustomChannel(server->target(), grpc::InsecureChannelCredentials(),
                                               own_connection);
  EXPECT_TRUE(health_with_header(fresh).ok());

  // The default limit takes the same header.
  auto by_default = testing::TestServer::start(testing::test_options());
  ASSERT_NE(by_default, nullptr);
  const grpc::Status taken = health_with_header(by_default->channel(), kLargeHeaderBytes);
  EXPECT_TRUE(taken.ok()) << taken.error_message();
}

TEST(MainPortLimits, AnIdleConnectionIsClosed) {
  ServerOptions options = testing::test_options();
  options.service.max_connection_idle = kShortConnectionTime;
  auto server = testing::TestServer::start(options);
  ASSERT_NE(server, nullptr);
  ASSERT_TRUE(health_with_header(server->channel()).ok());
  ASSERT_EQ(server->channel()->GetState(false), GRPC_CHANNEL_READY);
  EXPECT_TRUE(connection_closed_within(*server->channel(), scaled(5s)));
  EXPECT_TRUE(health_with_header(server->channel()).ok());  // a client reconnects when it calls

  // With the default idle time the connection stays open.
  auto by_default = testing::TestServer::start(testing::test_options());
  ASSERT_NE(by_default, nullptr);
  ASSERT_TRUE(health_with_header(by_default->channel()).ok());
  std::this_thread::sleep_for(4 * kShortConnectionTime);
  EXPECT_EQ(by_default->channel()->GetState(false), GRPC_CHANNEL_READY);
}

TEST(MainPortLimits, AConnectionIsClosedAtItsMaximumAge) {
  ServerOptions options = testing::test_options();
  options.service.max_connection_idle = std::chrono::milliseconds(0);  // gRPC's: never
  options.service.max_connection_age = kShortConnectionTime;
  options.service.max_connection_age_grace = kShortConnectionTime;
  auto server = testing::TestServer::start(options);
  ASSERT_NE(server, nullptr);
  ASSERT_TRUE(health_with_header(server->channel()).ok());
  EXPECT_TRUE(connection_closed_within(*server->channel(), scaled(5s)));
}

}  // namespace
}  // namespace modalfold::server
