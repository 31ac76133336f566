// The client against a hostile server: a fake modalfold.v1.ModalFold on loopback that claims
// huge arrays, pages forever, stalls, or ends streams half-way. The library returns a clear
// error within its deadlines, with bounded memory; the CLI exits with one line on stderr.

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "client/array_chunks.h"
#include "client/client.h"
#include "client_test_support.h"
#include "modalfold/v1/service.grpc.pb.h"

namespace modalfold {
namespace {

using namespace std::chrono_literals;

/// What the fake server does wrong.
enum class Hostility {
  kRepeatedPageToken,  ///< every page names the same next_page_token
  kEndlessPages,       ///< a new token on every page, forever
  kEmptyPagesWithToken,
  kHugeArray,         ///< GetMode and Step.positions claim more values than exist
  kClaimedButUnsent,  ///< GetMode claims the largest array a client accepts, sends one value
  kStall,             ///< every call waits until the client gives up
  kEndlessProgress,   ///< streams send progress until the client gives up
  kStreamCutShort,    ///< streams end OK before their result
  kStreamBroken,      ///< streams end UNAVAILABLE after a first event
};

/// A value beyond any real array: allocating it would need petabytes.
constexpr std::int64_t kAbsurdTotal = std::int64_t{1} << 50;
/// How long the fake server lets a stalled call wait at most (the client's deadline is far
/// shorter; this only keeps a broken client from holding the test forever).
constexpr auto kServerPatience = 20s;

class HostileService final : public v1::ModalFold::Service {
 public:
  explicit HostileService(Hostility hostility) : hostility_(hostility) {}
  std::atomic<int> pages_served{0};

  grpc::Status CreateSession(grpc::ServerContext* context, const v1::CreateSessionRequest*,
                             v1::Session*) override {
    return stall(context);
  }

  grpc::Status ListSessions(grpc::ServerContext* context, const v1::ListSessionsRequest* request,
                            v1::ListSessionsResponse* response) override {
    if (hostility_ == Hostility::kStall) return stall(context);
    const int page = pages_served++;
    if (hostility_ != Hostility::kEmptyPagesWithToken) {
      v1::Session* session = response->add_sessions();
      session->set_id(fmt_id(page));
    }
    response->set_next_page_token(hostility_ == Hostility::kRepeatedPageToken
                                      ? std::string("again")
                                      : request->page_token() + "x");
    return grpc::Status::OK;
  }

  grpc::Status ListJobs(grpc::ServerContext*, const v1::ListJobsRequest*,
                        v1::ListJobsResponse* response) override {
    const int page = pages_served++;
    response->add_jobs()->set_id(fmt_id(page));
    response->set_next_page_token("page-" + std::to_string(page));
    return grpc::Status::OK;
  }

  grpc::Status ComputeModes(grpc::ServerContext* context, const v1::ComputeModesRequest*,
                            grpc::ServerWriter<v1::ComputeModesEvent>* writer) override {
    v1::ComputeModesEvent progress;
    progress.set_phase("eigensolve");
    switch (hostility_) {
      case Hostility::kEndlessProgress: {
        const auto end = std::chrono::steady_clock::now() + kServerPatience;
        while (!context->IsCancelled() && std::chrono::steady_clock::now() < end) {
          if (!writer->Write(progress)) break;
          std::this_thread::sleep_for(1ms);
        }
        return grpc::Status::OK;
      }
      case Hostility::kStreamCutShort:
        writer->Write(progress);
        return grpc::Status::OK;
      case Hostility::kStreamBroken:
        writer->Write(progress);
        return {grpc::StatusCode::UNAVAILABLE, "connection reset"};
      default:
        writer->Write(progress);
        return stall(context);
    }
  }

  grpc::Status GetMode(grpc::ServerContext* context, const v1::GetModeRequest*,
                       grpc::ServerWriter<v1::ArrayChunk>* writer) override {
    v1::ArrayChunk chunk;
    chunk.set_precision(v1::PRECISION_DOUBLE);
    chunk.set_total(hostility_ == Hostility::kClaimedButUnsent ? kMaxArrayValues : kAbsurdTotal);
    const double value = 1.0;
    chunk.set_values(std::string(reinterpret_cast<const char*>(&value), sizeof value));
    writer->Write(chunk);
    if (hostility_ == Hostility::kHugeArray) {
      // Then chunks forever, far out in the claimed array.
      const auto end = std::chrono::steady_clock::now() + kServerPatience;
      for (std::int64_t offset = kAbsurdTotal / 2;
           !context->IsCancelled() && std::chrono::steady_clock::now() < end; offset += 1) {
        chunk.set_offset(offset);
        if (!writer->Write(chunk)) break;
      }
    }
    return grpc::Status::OK;
  }

  grpc::Status Extrapolate(grpc::ServerContext* context, const v1::ExtrapolateRequest*,
                           grpc::ServerWriter<v1::ExtrapolateEvent>* writer) override {
    v1::ExtrapolateEvent event;
    event.mutable_step()->set_step(1);
    if (hostility_ == Hostility::kHugeArray) {
      event.mutable_step()->mutable_positions()->set_total(kAbsurdTotal);
    }
    writer->Write(event);
    if (hostility_ == Hostility::kStreamBroken) return {grpc::StatusCode::UNAVAILABLE, "reset"};
    if (hostility_ == Hostility::kStall) return stall(context);
    return grpc::Status::OK;  // never a summary
  }

  grpc::Status WatchJob(grpc::ServerContext* context, const v1::WatchJobRequest*,
                        grpc::ServerWriter<v1::Job>*) override {
    return stall(context);
  }

 private:
  static std::string fmt_id(int n) { return "session-" + std::to_string(n); }
  static grpc::Status stall(grpc::ServerContext* context) {
    const auto end = std::chrono::steady_clock::now() + kServerPatience;
    while (!context->IsCancelled() && std::chrono::steady_clock::now() < end) {
      std::this_thread::sleep_for(5ms);
    }
    return {grpc::StatusCode::UNAVAILABLE, "stalled"};
  }
  const Hostility hostility_;
};

/// The fake server on an ephemeral loopback port.
class HostileServer {
 public:
  explicit HostileServer(Hostility hostility) : service_(hostility) {
    grpc::ServerBuilder builder;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port_);
    builder.RegisterService(&service_);
    server_ = builder.BuildAndStart();
  }
  ~HostileServer() { server_->Shutdown(std::chrono::system_clock::now() + 1s); }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  HostileService& service() { return service_; }

 private:
  HostileService service_;
  int port_ = 0;
  std::unique_ptr<grpc::Server> server_;
};

/// Short deadlines, one retry with a short backoff: a hang shows as a slow test.
constexpr auto kUnaryDeadline = 500ms;
constexpr auto kStreamDeadline = 800ms;

Client connect(const HostileServer& server) {
  RemoteOptions options;
  options.address = server.address();
  options.deadlines.unary = kUnaryDeadline;
  options.deadlines.stream = kStreamDeadline;
  options.retry.max_attempts = 2;
  options.retry.initial_backoff = 10ms;
  auto client = Client::connect_remote(options);
  EXPECT_TRUE(client.ok());
  return std::move(client).value();
}

/// Seconds since `start`.
double since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}
/// Far above any deadline here, far below a hang: the bound no call may pass.
constexpr double kNoHangSeconds = 15;

/// The client reports a deadline it hit as CANCELLED "deadline exceeded talking to ...".
void expect_deadline(const Status& status) {
  EXPECT_EQ(status.code(), StatusCode::kCancelled) << status.message();
  EXPECT_NE(status.message().find("deadline exceeded"), std::string::npos) << status.message();
}

long peak_rss_kib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;
}

TEST(HostileServer, PagingThatNeverEndsIsStopped) {
  for (Hostility hostility : {Hostility::kRepeatedPageToken, Hostility::kEmptyPagesWithToken}) {
    HostileServer server(hostility);
    Client client = connect(server);
    auto sessions = client.list_sessions();
    ASSERT_FALSE(sessions.ok());
    EXPECT_EQ(sessions.status().code(), StatusCode::kInternal);
    EXPECT_NE(sessions.status().message().find("ListSessions: the server sent"), std::string::npos)
        << sessions.status().message();
    EXPECT_LE(server.service().pages_served.load(), 2);
  }
  HostileServer server(Hostility::kEndlessPages);
  Client client = connect(server);
  auto jobs = client.list_jobs();
  ASSERT_FALSE(jobs.ok());
  EXPECT_NE(jobs.status().message().find("more than"), std::string::npos)
      << jobs.status().message();
  EXPECT_LE(server.service().pages_served.load(), 10000);
}

TEST(HostileServer, HugeArraysAreRefusedWithoutAllocatingThem) {
  HostileServer server(Hostility::kHugeArray);
  Client client = connect(server);
  const auto start = std::chrono::steady_clock::now();
  auto mode = client.get_mode("s", 0);
  ASSERT_FALSE(mode.ok());
  EXPECT_EQ(mode.status().code(), StatusCode::kInternal);
  EXPECT_NE(mode.status().message().find("claims"), std::string::npos) << mode.status().message();
  // Steps reach the caller as wire messages; decoding a step's positions is where the claim
  // is refused, before anything the size of the claim is allocated.
  Status positions = Status::ok_status();
  auto fold = client.extrapolate(v1::ExtrapolateRequest{}, [&](const v1::Step& step) {
    StatusOr<std::vector<double>> decoded = decode_array(step.positions());
    if (!decoded.ok()) positions = decoded.status();
    return decoded.ok();
  });
  EXPECT_FALSE(fold.ok());  // the caller stopped the stream at the broken step
  ASSERT_FALSE(positions.ok());
  EXPECT_NE(positions.message().find("claims"), std::string::npos) << positions.message();
  EXPECT_LT(since(start), modalfold::testing::scaled_seconds(kNoHangSeconds));
}

TEST(HostileServer, AClaimedArrayCostsOnlyWhatWasSent) {
  HostileServer server(Hostility::kClaimedButUnsent);
  Client client = connect(server);
  const long before = peak_rss_kib();
  auto mode = client.get_mode("s", 0);
  ASSERT_FALSE(mode.ok());
  EXPECT_NE(mode.status().message().find("received 1 of"), std::string::npos)
      << mode.status().message();
  // The claim is 24 million doubles (183 MiB); an array sized on trust would show here.
  constexpr long kAllowedGrowthKiB = 64 * 1024;
  EXPECT_LT(peak_rss_kib() - before, kAllowedGrowthKiB);
}

TEST(HostileServer, StallsEndAtTheDeadline) {
  HostileServer server(Hostility::kStall);
  Client client = connect(server);
  const auto start = std::chrono::steady_clock::now();
  auto session = client.create_session(v1::Scene{});
  expect_deadline(session.status());
  auto listed = client.list_sessions();
  expect_deadline(listed.status());
  auto modes = client.compute_modes("s", 10, v1::MASS_MODEL_LUMPED);
  expect_deadline(modes.status());
  auto fold = client.extrapolate(v1::ExtrapolateRequest{});
  expect_deadline(fold.status());
  // WatchJob reconnects on a timeout, at most RetryPolicy::max_attempts times without news.
  auto job = client.watch_job("s-j");
  expect_deadline(job.status());
  EXPECT_LT(since(start), modalfold::testing::scaled_seconds(kNoHangSeconds));
}

TEST(HostileServer, EndlessProgressEndsAtTheStreamDeadline) {
  HostileServer server(Hostility::kEndlessProgress);
  Client client = connect(server);
  const auto start = std::chrono::steady_clock::now();
  int events = 0;
  auto modes = client.compute_modes("s", 10, v1::MASS_MODEL_LUMPED, {},
                                    [&](const ModesProgress&) { return ++events > 0; });
  expect_deadline(modes.status());
  EXPECT_GT(events, 0);
  EXPECT_LT(since(start), modalfold::testing::scaled_seconds(kNoHangSeconds));
}

TEST(HostileServer, StreamsCutShortAreErrors) {
  {
    HostileServer server(Hostility::kStreamCutShort);
    Client client = connect(server);
    auto modes = client.compute_modes("s", 10, v1::MASS_MODEL_LUMPED);
    EXPECT_EQ(modes.status().code(), StatusCode::kInternal);
    EXPECT_NE(modes.status().message().find("without a result"), std::string::npos);
    int steps = 0;
    auto fold =
        client.extrapolate(v1::ExtrapolateRequest{}, [&](const v1::Step&) { return ++steps > 0; });
    EXPECT_EQ(fold.status().code(), StatusCode::kInternal);
    EXPECT_NE(fold.status().message().find("without a summary"), std::string::npos);
    EXPECT_EQ(steps, 1);
  }
  HostileServer server(Hostility::kStreamBroken);
  Client client = connect(server);
  auto modes = client.compute_modes("s", 10, v1::MASS_MODEL_LUMPED);
  EXPECT_EQ(modes.status().code(), StatusCode::kUnavailable);
  auto fold = client.extrapolate(v1::ExtrapolateRequest{});
  EXPECT_EQ(fold.status().code(), StatusCode::kUnavailable);
}

TEST(HostileServer, CliGivesOneLineAndAnExitCode) {
  client_test::TempDir dir;
  HostileServer server(Hostility::kRepeatedPageToken);
  const auto result = client_test::run_program(
      MODALFOLD_CLI_PATH, {"sessions", "list", "--server", server.address()}, dir.path());
  EXPECT_EQ(result.exit_code, 1) << result.err;
  EXPECT_EQ(client_test::lines_of(result.err).size(), 1u) << result.err;
  EXPECT_NE(result.err.find("next_page_token"), std::string::npos) << result.err;
}

/// The CLI's --deadline for the stall tests, and the bound past it that counts as a hang
/// (process start, connection, the embedded gRPC's shutdown).
constexpr double kCliDeadlineSeconds = 1.0;
constexpr double kCliSlackSeconds = 4.0;

/// How long a job watch may take against a server that never answers: one deadline per
/// connection, RetryPolicy::max_attempts of them, with the backoffs between them.
double silent_watch_seconds(double deadline) {
  const RetryPolicy policy;
  double seconds = deadline;
  double backoff = std::chrono::duration<double>(policy.initial_backoff).count();
  for (int attempt = 1; attempt < policy.max_attempts; ++attempt) {
    seconds +=
        deadline + std::min(backoff, std::chrono::duration<double>(policy.max_backoff).count());
    backoff *= policy.multiplier;
  }
  return seconds;
}

TEST(HostileServer, CliGivesUpOnAStalledServerAtItsDeadline) {
  client_test::TempDir dir;
  HostileServer server(Hostility::kStall);
  const std::string deadline = std::to_string(kCliDeadlineSeconds);
  const std::string scene = std::string(MODALFOLD_EXAMPLES_DIR) + "/scenes/square20x20.json";
  struct Case {
    std::vector<std::string> args;
    double longest;  ///< seconds, before the slack
  };
  // A request (ListSessions), a scene command's first call (CreateSession), a job watch.
  const std::vector<Case> cases = {
      {{"sessions", "list", "--server", server.address(), "--deadline", deadline},
       kCliDeadlineSeconds},
      {{"modes", scene, "--server", server.address(), "--deadline", deadline, "-q"},
       kCliDeadlineSeconds},
      {{"jobs", "watch", "s-j", "--server", server.address(), "--deadline", deadline, "-q"},
       silent_watch_seconds(kCliDeadlineSeconds)},
  };
  for (const Case& c : cases) {
    const std::string& command = c.args[0];
    const auto start = std::chrono::steady_clock::now();
    const auto result = client_test::run_program(MODALFOLD_CLI_PATH, c.args, dir.path());
    const double seconds = since(start);
    EXPECT_EQ(result.exit_code, 1) << command << ": " << result.err;
    ASSERT_EQ(client_test::lines_of(result.err).size(), 1u) << command << ": " << result.err;
    EXPECT_NE(result.err.find("deadline exceeded talking to " + server.address()),
              std::string::npos)
        << result.err;
    EXPECT_GE(seconds, kCliDeadlineSeconds) << command << " gave up before its deadline";
    EXPECT_LT(seconds, c.longest + modalfold::testing::scaled_seconds(kCliSlackSeconds))
        << command << " hung past its deadline";
  }
}

TEST(HostileServer, CliRefusesADeadlineThatIsNoDuration) {
  client_test::TempDir dir;
  for (const std::string bad : {"0", "-1", "nan", "1e300", "soon"}) {
    const auto result = client_test::run_program(
        MODALFOLD_CLI_PATH, {"sessions", "list", "--server", "127.0.0.1:1", "--deadline", bad},
        dir.path());
    EXPECT_EQ(result.exit_code, 2) << bad << ": " << result.err;
    ASSERT_EQ(client_test::lines_of(result.err).size(), 1u) << bad << ": " << result.err;
    EXPECT_NE(result.err.find("--deadline"), std::string::npos) << result.err;
  }
}

}  // namespace
}  // namespace modalfold
