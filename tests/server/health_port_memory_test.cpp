/// The health port (--health-listen) is the daemon's one door without a token, so what an
/// unauthenticated caller can make it hold must be small: many concurrent oversized health
/// requests, over several connections, may not grow the daemon's peak resident memory by
/// more than a few MiB, and afterwards health still answers SERVING and the main port still
/// serves. Measured on the real daemon (its /proc/<pid>/status). And one connection holds one
/// call at a time there (a probe makes no more).

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <string>
#include <thread>
#include <vector>

#include "grpc/health/v1/health.grpc.pb.h"
#include "tests/server/daemon_process.h"
#include "tests/server/test_server.h"

namespace modalfold::server {
namespace {

using namespace std::chrono_literals;
using grpc::health::v1::HealthCheckRequest;
using grpc::health::v1::HealthCheckResponse;
using testing::context;

/// Each hostile request: a service name of 16 MiB, 4096 times the health port's receive
/// limit.
constexpr std::size_t kOversizedBytes = 16 << 20;
/// Separate TCP connections (a per-connection stream cap alone bounds nothing), and calls on
/// each at once: 16 requests, 256 MiB in all, that a transport buffering them whole would hold.
constexpr int kConnections = 4;
constexpr int kCallsPerConnection = 4;
/// What they may add to the daemon's peak RSS. The health port's guard closes each flooding
/// connection once 16 KiB of its request have passed (server/health_port_guard.h), so gRPC
/// holds at most that per connection and the guard 8 KiB: measured 0.23–0.40 MB (idle and at a
/// load of 6), where gRPC alone (its quota's reclaimer racing the arrivals) let 2–17 MB through.
/// The margin is for gRPC's per-connection state and its threads' stacks as they grow.
constexpr std::int64_t kAllowedHealthFloodGrowth = 2 << 20;

/// A channel of its own (a local subchannel pool: channels with equal arguments would
/// otherwise share one connection) that may send the oversized requests.
std::unique_ptr<grpc::health::v1::Health::Stub> health_stub(int port) {
  grpc::ChannelArguments args;
  args.SetMaxSendMessageSize(2 * static_cast<int>(kOversizedBytes));
  args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
  return grpc::health::v1::Health::NewStub(grpc::CreateCustomChannel(
      "127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials(), args));
}

grpc::Status check(grpc::health::v1::Health::Stub& stub, const std::string& service,
                   HealthCheckResponse* response) {
  HealthCheckRequest request;
  request.set_service(service);
  return stub.Check(context(30s).get(), request, response);
}

/// Sends every oversized request at once; returns their statuses.
std::vector<grpc::Status> flood(int port) {
  std::vector<std::unique_ptr<grpc::health::v1::Health::Stub>> stubs;
  for (int c = 0; c < kConnections; ++c) stubs.push_back(health_stub(port));
  const std::string oversized(kOversizedBytes, 'x');
  std::vector<grpc::Status> statuses(kConnections * kCallsPerConnection);
  std::vector<std::thread> callers;
  for (int c = 0; c < kConnections; ++c) {
    for (int k = 0; k < kCallsPerConnection; ++k) {
      grpc::Status* status = &statuses[static_cast<std::size_t>(c * kCallsPerConnection + k)];
      grpc::health::v1::Health::Stub* stub = stubs[static_cast<std::size_t>(c)].get();
      callers.emplace_back([stub, status, &oversized] {
        HealthCheckResponse response;
        *status = check(*stub, oversized, &response);
      });
    }
  }
  for (std::thread& caller : callers) caller.join();
  return statuses;
}

/// modalfoldd with a health port, both on loopback, without tokens.
class HealthPortMemory : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_NE(daemon_.health_port(), 0) << testing::text_of(log_); }
  testing::TempDir dir_;
  std::filesystem::path log_ = dir_.path() / "daemon.log";
  testing::Daemon daemon_{{"--listen", "127.0.0.1:0", "--health-listen", "127.0.0.1:0"}, log_};
};

TEST_F(HealthPortMemory, ConcurrentOversizedRequestsLeaveThePeakRssAndBothPortsServing) {
  const testing::Daemon& daemon = daemon_;
  auto probe = health_stub(daemon.health_port());
  HealthCheckResponse response;
  // Warm up the health server's connection handling with a normal check first.
  ASSERT_TRUE(check(*probe, "", &response).ok());
  const std::int64_t before = testing::peak_rss_bytes(daemon.pid());
  ASSERT_GT(before, 0);

  for (const grpc::Status& status : flood(daemon.health_port())) {
    // Its connection closed by the guard (UNAVAILABLE), or refused by gRPC's receive limit or
    // quota (RESOURCE_EXHAUSTED): never parsed (that would be NOT_FOUND).
    EXPECT_TRUE(status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED ||
                status.error_code() == grpc::StatusCode::UNAVAILABLE)
        << status.error_code() << ": " << status.error_message();
  }
  const std::int64_t after = testing::peak_rss_bytes(daemon.pid());
  EXPECT_LT(after - before, kAllowedHealthFloodGrowth)
      << "peak RSS " << before << " -> " << after << " bytes";

  auto fresh = health_stub(daemon.health_port());
  const grpc::Status health = check(*fresh, "modalfold.v1.ModalFold", &response);
  ASSERT_TRUE(health.ok()) << health.error_message();
  EXPECT_EQ(response.status(), HealthCheckResponse::SERVING);
  v1::ListSessionsResponse sessions;
  const grpc::Status listed =
      daemon.stub()->ListSessions(context(30s).get(), v1::ListSessionsRequest(), &sessions);
  EXPECT_TRUE(listed.ok()) << listed.error_message();
}

TEST_F(HealthPortMemory, AConnectionHoldsOneCallAtATime) {
  const testing::Daemon& daemon = daemon_;
  auto stub = health_stub(daemon.health_port());
  // A Watch stays open: it holds the connection's one stream.
  grpc::ClientContext watching;
  HealthCheckRequest request;
  auto watch = stub->Watch(&watching, request);
  HealthCheckResponse response;
  ASSERT_TRUE(watch->Read(&response));
  EXPECT_EQ(response.status(), HealthCheckResponse::SERVING);
  // A second call on the same connection waits for a stream until its deadline.
  const auto waiting = std::chrono::steady_clock::now();
  auto short_deadline = testing::expiring_context(500ms);
  const grpc::Status queued = stub->Check(short_deadline.get(), request, &response);
  EXPECT_EQ(queued.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << queued.error_message();
  EXPECT_GE(std::chrono::steady_clock::now() - waiting, 500ms);
  // Another connection is served meanwhile, and this one once the Watch ends.
  auto other = health_stub(daemon.health_port());
  EXPECT_TRUE(check(*other, "", &response).ok());
  watching.TryCancel();
  EXPECT_EQ(watch->Finish().error_code(), grpc::StatusCode::CANCELLED);
  const grpc::Status after = check(*stub, "", &response);
  ASSERT_TRUE(after.ok()) << after.error_message();
  EXPECT_EQ(response.status(), HealthCheckResponse::SERVING);
}

}  // namespace
}  // namespace modalfold::server
