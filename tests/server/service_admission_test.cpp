/// Admission control and limits end to end: hostile requests against the real daemon under
/// an address-space cap, threads clamped and reported, --max-job-seconds, waiting for a
/// busy session, and a client that stops reading.

#include <fcntl.h>
#include <fmt/format.h>
#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <future>
#include <string>
#include <thread>
#include <vector>

#include "core/model/sheet.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "scene/scene_convert.h"
#include "server/memory_budget.h"
#include "server/memory_estimate.h"
#include "server/request_plans.h"
#include "server/session_store.h"
#include "server/streaming_call.h"
#include "tests/server/daemon_process.h"
#include "tests/server/test_server.h"

namespace modalfold::server {
namespace {

using namespace std::chrono_literals;
using modalfold::testing::scaled;
using testing::context;

constexpr std::int64_t kGibibyte = std::int64_t{1} << 30;
/// The catalogue daemon's --max-receive-bytes and --max-faces. The face-count cases sit at
/// this limit, and the daemon receives and parses a message that size inside the timed call:
/// 4 MiB keeps that well under the second on a loaded 2-core machine (8 MiB took up to 1.13 s
/// at a load average of 10).
constexpr int kReceiveLimit = 4 << 20;
constexpr int kMaxFaces = 1'000'000;

v1::Scene square_scene(int cells) { return testing::small_scene(cells); }

/// Mode 6 folds a 12×12 sheet over onto itself at 260° per hinge; with d̂ at 0.49 of the mean
/// edge (the most a scene may ask) its layers hold many pairs within d̂, and from about the
/// eighth step contact's Hessian entries (the upper triangle of each pair's block) need more
/// than the estimate's share for them (44 KiB per face and the factor: 13.1 MiB here; 13.7 MiB
/// at step 8, 14.7 MiB by step 9). At 200° they stay within about 13.4 MiB: too near the share
/// to test growth with.
constexpr int kOverlappingFoldCells = 12;
constexpr int kOverlappingFoldModes = 20;
constexpr int kOverlappingFoldSteps = 10;
constexpr double kOverlappingFoldDegrees = 260;

v1::Scene overlapping_fold_scene() {
  constexpr double kActivationEdgeFraction = 0.49;
  v1::Scene scene = square_scene(kOverlappingFoldCells);
  auto converted = scene::to_sheet_spec(scene, "");
  auto sheet = converted.ok() ? Sheet::create(converted->spec) : converted.status();
  EXPECT_TRUE(sheet.ok()) << sheet.status().message();
  if (!sheet.ok()) return scene;
  scene.mutable_contact()->set_mode(v1::CONTACT_MODE_AUTO);
  scene.mutable_contact()->set_activation_distance(kActivationEdgeFraction *
                                                   sheet->mean_edge_length());
  return scene;
}

v1::ExtrapolateRequest overlapping_fold_request(const std::string& session_id) {
  return testing::extrapolate_request(session_id, 6, kOverlappingFoldDegrees,
                                      kOverlappingFoldSteps);
}

/// modalfoldd in a child process, its address space capped, serving on a unix socket.
class CappedDaemon {
 public:
  CappedDaemon(std::int64_t address_space, const std::vector<std::string>& flags)
      : socket_(dir_.path() / "modalfoldd.sock") {
    pid_ = ::fork();
    if (pid_ == 0) {
      const rlimit cap{static_cast<rlim_t>(address_space), static_cast<rlim_t>(address_space)};
      ::setrlimit(RLIMIT_AS, &cap);
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, STDOUT_FILENO);
      std::vector<std::string> args{MODALFOLDD_PATH, "--listen", "unix:" + socket_.string(),
                                    "--log-level", "error"};
      args.insert(args.end(), flags.begin(), flags.end());
      std::vector<char*> argv;
      for (auto& arg : args) argv.push_back(arg.data());
      argv.push_back(nullptr);
      ::execv(MODALFOLDD_PATH, argv.data());
      ::_exit(127);
    }
    channel_ = grpc::CreateChannel("unix:" + socket_.string(), grpc::InsecureChannelCredentials());
    EXPECT_TRUE(channel_->WaitForConnected(std::chrono::system_clock::now() + scaled(20s)))
        << "daemon did not start";
  }
  ~CappedDaemon() {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
  }
  bool alive() const { return ::waitpid(pid_, nullptr, WNOHANG) == 0; }
  std::shared_ptr<grpc::Channel> channel() const { return channel_; }

 private:
  testing::TempDir dir_;
  std::filesystem::path socket_;
  pid_t pid_ = -1;
  std::shared_ptr<grpc::Channel> channel_;
};

struct Hostile {
  std::string name;
  std::function<grpc::Status(v1::ModalFold::Stub&)> call;
};

grpc::Status modes_call(v1::ModalFold::Stub& stub, v1::ComputeModesRequest request) {
  auto ctx = context(20s);
  auto reader = stub.ComputeModes(ctx.get(), request);
  return testing::read_all(*reader).status;
}

grpc::Status extrapolate_call(v1::ModalFold::Stub& stub, v1::ExtrapolateRequest request) {
  auto ctx = context(20s);
  auto reader = stub.Extrapolate(ctx.get(), request);
  return testing::read_all(*reader).status;
}

grpc::Status design_call(v1::ModalFold::Stub& stub, v1::StartDesignJobRequest request) {
  v1::Job job;
  return stub.StartDesignJob(context(20s).get(), request, &job);
}

grpc::Status create_call(v1::ModalFold::Stub& stub, const v1::Scene& scene) {
  v1::CreateSessionRequest request;
  *request.mutable_scene() = scene;
  v1::Session session;
  return stub.CreateSession(context(20s).get(), request, &session);
}

/// CreateSession with a request serialized beforehand, through the generic stub.
grpc::Status create_call_from_bytes(const std::shared_ptr<grpc::Channel>& channel,
                                    const grpc::ByteBuffer& request) {
  grpc::GenericStub generic(channel);
  auto ctx = context(20s);
  grpc::ByteBuffer response;
  std::promise<grpc::Status> done;
  generic.UnaryCall(ctx.get(), "/modalfold.v1.ModalFold/CreateSession", grpc::StubOptions(),
                    &request, &response,
                    [&done](grpc::Status status) { done.set_value(std::move(status)); });
  return done.get_future().get();
}

v1::ComputeModesRequest modes_request(const std::string& session, int count) {
  v1::ComputeModesRequest request;
  request.set_session_id(session);
  request.set_count(count);
  return request;
}

v1::StartDesignJobRequest design_request(const std::string& session, std::vector<int> modes) {
  v1::StartDesignJobRequest request;
  request.set_session_id(session);
  for (int mode : modes) request.mutable_spec()->add_modes(mode);
  v1::SphereTarget* sphere = request.mutable_spec()->mutable_objective()->mutable_sphere();
  for (int a = 0; a < 3; ++a) sphere->add_center(a == 2 ? 0.05 : 0.1);
  sphere->set_radius(0.1);
  return request;
}

std::vector<Hostile> catalogue(const std::shared_ptr<grpc::Channel>& channel,
                               const std::string& s20, const std::string& s70,
                               const std::string& s100) {
  std::vector<Hostile> cases;
  const auto add = [&](std::string name, std::function<grpc::Status(v1::ModalFold::Stub&)> call) {
    cases.push_back({std::move(name), std::move(call)});
  };
  add("1024 threads on 100x100", [=](auto& stub) {
    auto request = modes_request(s100, 10);
    request.mutable_solver()->set_threads(1024);
    return modes_call(stub, request);
  });
  add("15000 modes of 70x70",
      [=](auto& stub) { return modes_call(stub, modes_request(s70, 15000)); });
  add("1000 modes of 100x100",
      [=](auto& stub) { return modes_call(stub, modes_request(s100, 1000)); });
  add("Krylov 100000 on 70x70", [=](auto& stub) {
    auto request = modes_request(s70, 20);
    request.mutable_solver()->set_krylov_size(100000);
    return modes_call(stub, request);
  });
  add("Krylov 30000 on 100x100", [=](auto& stub) {
    auto request = modes_request(s100, 20);
    request.mutable_solver()->set_krylov_size(30000);
    return modes_call(stub, request);
  });
  add("threads beyond the wire's bound", [=](auto& stub) {
    auto request = modes_request(s20, 20);
    request.mutable_solver()->set_threads(5000);
    return modes_call(stub, request);
  });
  add("no modes", [=](auto& stub) { return modes_call(stub, modes_request(s20, 0)); });
  add("Extrapolate mode 14999 of 70x70",
      [=](auto& stub) { return extrapolate_call(stub, testing::extrapolate_request(s70, 14999)); });
  add("Extrapolate 1024 threads on 100x100", [=](auto& stub) {
    auto request = testing::extrapolate_request(s100, 6);
    request.mutable_solver()->set_threads(1024);
    return extrapolate_call(stub, request);
  });
  add("100 blended high modes of 100x100", [=](auto& stub) {
    v1::ExtrapolateRequest request = testing::extrapolate_request(s100, 900);
    for (int mode = 901; mode < 1000; ++mode) request.add_modes()->set_mode(mode);
    return extrapolate_call(stub, request);
  });
  add("positions every step of 10000 on 100x100", [=](auto& stub) {
    auto request = testing::extrapolate_request(s100, 6, 90, 10000);
    request.set_positions_every(1);
    return extrapolate_call(stub, request);
  });
  add("positions every step of 10000 on 70x70", [=](auto& stub) {
    auto request = testing::extrapolate_request(s70, 6, 90, 10000);
    request.set_positions_every(1);
    return extrapolate_call(stub, request);
  });
  add("10000 steps x 100000 Newton iterations", [=](auto& stub) {
    auto request = testing::extrapolate_request(s20, 6, 90, 10000);
    request.mutable_solver()->set_newton_max_iterations(100000);
    return extrapolate_call(stub, request);
  });
  add("100000 steps", [=](auto& stub) {
    return extrapolate_call(stub, testing::extrapolate_request(s20, 6, 90, 100000));
  });
  add("design on mode 14999 of 70x70",
      [=](auto& stub) { return design_call(stub, design_request(s70, {14999})); });
  add("design on mode 999 of 100x100",
      [=](auto& stub) { return design_call(stub, design_request(s100, {999})); });
  add("design with 1024 threads on 100x100", [=](auto& stub) {
    auto request = design_request(s100, {6});
    request.mutable_spec()->mutable_solver()->set_threads(1024);
    return design_call(stub, request);
  });
  add("design with 100000 iterations", [=](auto& stub) {
    auto request = design_request(s20, {6});
    request.mutable_spec()->set_max_iterations(100000);
    return design_call(stub, request);
  });
  add("design with 10^7 iterations", [=](auto& stub) {
    auto request = design_request(s20, {6});
    request.mutable_spec()->set_max_iterations(10000000);
    return design_call(stub, request);
  });
  add("design Newton 100000 iterations", [=](auto& stub) {
    auto request = design_request(s20, {6});
    request.mutable_spec()->mutable_solver()->set_newton_max_iterations(100000);
    return design_call(stub, request);
  });
  add("rectangle 100000x100000", [](auto& stub) {
    v1::Scene scene = square_scene(1);
    scene.mutable_mesh()->mutable_rectangle()->set_nx(100000);
    scene.mutable_mesh()->mutable_rectangle()->set_ny(100000);
    return create_call(stub, scene);
  });
  add("rectangle 10000x10000", [](auto& stub) { return create_call(stub, square_scene(10000)); });
  add("disk of 10000 rings", [](auto& stub) {
    v1::Scene scene;
    scene.mutable_mesh()->mutable_disk()->set_radius(0.1);
    scene.mutable_mesh()->mutable_disk()->set_resolution(10000);
    return create_call(stub, scene);
  });
  // Built and serialized here, outside the timed calls, and sent as bytes: the timed window
  // holds the server's refusal, not the client's serialization of 8 MB. One-byte face
  // indices just under and just over the daemon's --max-receive-bytes (kReceiveLimit), far
  // over its --max-faces.
  const auto faces_request = [](int faces) {
    v1::CreateSessionRequest request;
    v1::InlineMesh* mesh = request.mutable_scene()->mutable_mesh()->mutable_inline_mesh();
    for (double value : {0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0}) mesh->add_vertices(value);
    mesh->mutable_faces()->Resize(3 * faces, 0);
    for (int i = 0; i < 3 * faces; ++i) mesh->set_faces(i, i % 3);
    const std::string bytes = request.SerializeAsString();
    grpc::Slice slice(bytes);
    return std::make_shared<const grpc::ByteBuffer>(&slice, 1);
  };
  constexpr int kBytesPerFace = 3;
  for (const int faces :
       {kReceiveLimit / kBytesPerFace - kReceiveLimit / 64, kReceiveLimit / kBytesPerFace + 1}) {
    const auto request = faces_request(faces);
    add(fmt::format("{} faces, {} bytes against a limit of {}", faces, request->Length(),
                    kReceiveLimit),
        [request, channel](auto&) { return create_call_from_bytes(channel, *request); });
  }
  add("page of a million sessions", [](auto& stub) {
    v1::ListSessionsRequest request;
    request.set_page_size(1000000);
    v1::ListSessionsResponse response;
    return stub.ListSessions(context(20s).get(), request, &response);
  });
  return cases;
}

TEST(Admission, TheDefaultBudgetCountsTheAddressSpaceLimit) {
  // No --max-memory: under a 3 GiB address space the daemon budgets what that leaves, not
  // what the machine or its cgroup has.
  constexpr std::int64_t kAddressSpace = 3 * kGibibyte;
  testing::TempDir dir;
  const std::filesystem::path log = dir.path() / "modalfoldd.log";
  testing::DaemonFaults faults;
  faults.address_space_bytes = kAddressSpace;
  testing::Daemon daemon({"--listen", "127.0.0.1:0"}, log, faults);
  ASSERT_NE(daemon.port(), 0) << testing::text_of(log);
  const std::int64_t expected =
      default_memory_budget(physical_memory(), cgroup_memory_limit(), kAddressSpace);
  EXPECT_LT(expected, kAddressSpace);
  const std::string text = testing::text_of(log);
  EXPECT_NE(text.find("memory budget " + format_bytes(expected) + ","), std::string::npos) << text;
}

TEST(Admission, HostileRequestsAreRefusedQuicklyAndTheDaemonStaysUp) {
  // 1 GiB of budget under a 3 GiB address space: today's daemon (no admission) meets
  // bad_alloc or a failed thread start on the first cases, or computes for minutes.
  CappedDaemon daemon(3 * kGibibyte,
                      {"--workers", "2", "--max-memory", "1G", "--max-threads-per-job", "1024",
                       "--max-receive-bytes", std::to_string(kReceiveLimit), "--max-faces",
                       std::to_string(kMaxFaces)});
  auto stub = v1::ModalFold::NewStub(daemon.channel());
  std::vector<std::string> ids;
  for (int cells : {20, 70, 100}) {
    v1::CreateSessionRequest request;
    *request.mutable_scene() = square_scene(cells);
    v1::Session session;
    const grpc::Status created = stub->CreateSession(context().get(), request, &session);
    ASSERT_TRUE(created.ok()) << created.error_message();
    ids.push_back(session.id());
  }
  const auto cases = catalogue(daemon.channel(), ids[0], ids[1], ids[2]);
  ASSERT_GE(cases.size(), 20u);
  for (const Hostile& hostile : cases) {
    const auto start = std::chrono::steady_clock::now();
    const grpc::Status status = hostile.call(*stub);
    const auto elapsed = std::chrono::steady_clock::now() - start;
    EXPECT_TRUE(status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED ||
                status.error_code() == grpc::StatusCode::INVALID_ARGUMENT)
        << hostile.name << ": " << status.error_code() << " " << status.error_message();
    EXPECT_FALSE(status.error_message().empty()) << hostile.name;
    EXPECT_LT(elapsed, scaled(1s)) << hostile.name;
    ASSERT_TRUE(daemon.alive()) << "the daemon died on: " << hostile.name;
  }
  // A refusal names the estimate and the budget.
  auto request = modes_request(ids[2], 10);
  request.mutable_solver()->set_threads(1024);
  const grpc::Status refused = modes_call(*stub, request);
  EXPECT_NE(refused.error_message().find("estimated"), std::string::npos)
      << refused.error_message();
  EXPECT_NE(refused.error_message().find("1 GiB"), std::string::npos) << refused.error_message();

  auto health = grpc::health::v1::Health::NewStub(daemon.channel());
  grpc::health::v1::HealthCheckRequest check;
  grpc::health::v1::HealthCheckResponse serving;
  ASSERT_TRUE(health->Check(context().get(), check, &serving).ok());
  EXPECT_EQ(serving.status(), grpc::health::v1::HealthCheckResponse::SERVING);
  // Normal requests still work, nothing is left reserved.
  EXPECT_TRUE(modes_call(*stub, modes_request(ids[0], 20)).ok());
  EXPECT_TRUE(extrapolate_call(*stub, testing::extrapolate_request(ids[0])).ok());
  EXPECT_TRUE(daemon.alive());
}

class AdmissionService : public ::testing::Test {
 protected:
  void start(ServerOptions options) {
    server_ = testing::TestServer::start(options);
    ASSERT_TRUE(server_);
    stub_ = server_->stub();
  }
  std::unique_ptr<testing::TestServer> server_;
  std::unique_ptr<v1::ModalFold::Stub> stub_;
};

TEST_F(AdmissionService, ThreadsAreClampedAndTheResponseSaysSo) {
  ServerOptions options = testing::test_options();
  options.service.limits.max_threads_per_job = 1;
  start(options);
  const v1::Session session = testing::create_session(*stub_);
  auto request = modes_request(session.id(), 20);
  request.mutable_solver()->set_threads(64);
  auto ctx = context();
  auto reader = stub_->ComputeModes(ctx.get(), request);
  auto modes = testing::read_all(*reader);
  ASSERT_TRUE(modes.status.ok()) << modes.status.error_message();
  ASSERT_TRUE(modes.events.back().has_result());
  const v1::AppliedLimits& limits = modes.events.back().result().limits();
  EXPECT_EQ(limits.threads(), 1);
  EXPECT_EQ(limits.threads_requested(), 64);
  EXPECT_TRUE(limits.threads_clamped());

  auto fold = testing::extrapolate_request(session.id());
  fold.mutable_solver()->set_threads(8);
  auto fold_ctx = context();
  auto fold_reader = stub_->Extrapolate(fold_ctx.get(), fold);
  auto folded = testing::read_all(*fold_reader);
  ASSERT_TRUE(folded.status.ok()) << folded.status.error_message();
  EXPECT_TRUE(folded.events.back().summary().limits().threads_clamped());
  EXPECT_EQ(folded.events.back().summary().limits().threads(), 1);

  auto design = design_request(session.id(), {6});
  design.mutable_spec()->mutable_solver()->set_threads(4);
  design.mutable_spec()->set_max_iterations(2);
  v1::Job job;
  ASSERT_TRUE(stub_->StartDesignJob(context().get(), design, &job).ok());
  EXPECT_TRUE(job.limits().threads_clamped());
  EXPECT_EQ(job.spec().solver().threads(), 1);  // what the job runs with

  // Within the cap: not clamped.
  auto fine = modes_request(session.id(), 20);
  fine.mutable_solver()->set_threads(1);
  auto fine_ctx = context();
  auto fine_reader = stub_->ComputeModes(fine_ctx.get(), fine);
  auto fine_modes = testing::read_all(*fine_reader);
  ASSERT_TRUE(fine_modes.status.ok());
  EXPECT_FALSE(fine_modes.events.back().result().limits().threads_clamped());
}

/// The fold of the --max-job-seconds test: far more steps than any limit below lets it run.
constexpr int kLimitedFoldSteps = 5000;
constexpr double kLimitedFoldDegrees = 170;
/// Its first steps, timed first, and how many times their time the limit allows.
constexpr int kTimedFoldSteps = 3;
constexpr int kLimitOverTimedFold = 4;

TEST_F(AdmissionService, MaxJobSecondsEndsDeadlineExceededWithThePartialResult) {
  const v1::Scene scene = square_scene(24);
  // The first `steps` of the limited fold (its fixed steps are of one angle).
  const auto fold_request = [](const std::string& session, int steps) {
    return testing::extrapolate_request(session, 6, kLimitedFoldDegrees * steps / kLimitedFoldSteps,
                                        steps);
  };
  // The limit must cut the fold after its first steps, on any build and load: so it is a few
  // times what the fold's setup and first kTimedFoldSteps take here (measured on a server
  // without the limit, so it needs no time scale), and at least a second.
  start(testing::test_options());
  const v1::Session timed = testing::create_session(*stub_, scene);
  ASSERT_TRUE(testing::compute_modes(*stub_, timed.id(), 20).status.ok());  // cached
  const auto timed_start = std::chrono::steady_clock::now();
  auto timed_ctx = context();
  ASSERT_TRUE(testing::read_all(
                  *stub_->Extrapolate(timed_ctx.get(), fold_request(timed.id(), kTimedFoldSteps)))
                  .status.ok());
  const auto timed_fold = std::chrono::duration_cast<std::chrono::milliseconds>(
      std::chrono::steady_clock::now() - timed_start);
  const auto limit = std::max<std::chrono::milliseconds>(1s, kLimitOverTimedFold * timed_fold);
  RecordProperty("max_job_ms", std::to_string(limit.count()));
  server_.reset();

  ServerOptions options = testing::test_options();
  options.service.limits.max_job_duration = limit;
  start(options);
  const v1::Session session = testing::create_session(*stub_, scene);
  ASSERT_TRUE(testing::compute_modes(*stub_, session.id(), 20).status.ok());  // cached
  const auto start_time = std::chrono::steady_clock::now();
  auto ctx = context(limit + 30s);
  auto reader = stub_->Extrapolate(ctx.get(), fold_request(session.id(), kLimitedFoldSteps));
  auto result = testing::read_all(*reader);
  // Stopped within a few seconds of the limit (the token is polled every Newton iteration).
  EXPECT_LT(std::chrono::steady_clock::now() - start_time, limit + scaled(9s));
  EXPECT_EQ(result.status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED)
      << result.status.error_message();
  EXPECT_NE(result.status.error_message().find("--max-job-seconds"), std::string::npos);
  int steps = 0;
  for (const auto& event : result.events) steps += event.has_step() ? 1 : 0;
  EXPECT_GT(steps, 0);                  // the steps so far reached the client
  EXPECT_LT(steps, kLimitedFoldSteps);  // and it did stop
}

/// What the service reserves for the overlapping fold (modes cached) and what of it the
/// fold's solves may hold before they must grow the reservation.
struct OverlappingFoldMemory {
  std::int64_t allowance = 0;  ///< extrapolation_state_allowance
  std::int64_t estimate = 0;   ///< extrapolation_bytes
  std::int64_t reserved = 0;   ///< the estimate and the stream's buffer
  std::int64_t modes = 0;      ///< computing its modes first
};

OverlappingFoldMemory overlapping_fold_memory() {
  const v1::Scene scene = overlapping_fold_scene();
  auto converted = scene::to_sheet_spec(scene, "");
  auto sheet = converted.ok() ? Sheet::create(converted->spec) : converted.status();
  EXPECT_TRUE(sheet.ok());
  if (!sheet.ok()) return {};
  const SheetSize size = sheet_size(*sheet);
  auto plan = plan_extrapolation(overlapping_fold_request("s"), scene, *sheet);
  EXPECT_TRUE(plan.ok());
  if (!plan.ok()) return {};
  ModeOptions modes;
  modes.count = kOverlappingFoldModes;
  OverlappingFoldMemory memory;
  memory.allowance = extrapolation_state_allowance(size, *plan, true);
  memory.estimate = extrapolation_bytes(size, *plan, true);
  memory.reserved =
      memory.estimate + extrapolation_stream_bytes(size, *plan, kStreamPayloadCapacity);
  memory.modes = mode_solve_bytes(size, modes);
  return memory;
}

/// The budget's room for a fold's growth in the tests below: contact's share of the
/// estimate is 13.1 MiB here, and the fold outgrows it by more than this at about the eighth
/// step (13.7 MiB there, 14.7 MiB by step 9).
constexpr std::int64_t kFoldGrowthRoom = std::int64_t{256} << 10;

TEST_F(AdmissionService, AFoldWhoseContactOutgrowsItsLimitEndsResourceExhaustedAfterItsSteps) {
  // The budget admits the fold with kFoldGrowthRoom beyond its reservation: what contact
  // decides may grow the reservation that far, and no further.
  const OverlappingFoldMemory fold = overlapping_fold_memory();
  const std::int64_t allowance = fold.allowance;
  const std::int64_t estimate = fold.estimate;
  ServerOptions options = testing::test_options();
  options.service.max_memory_bytes = std::max(fold.reserved + kFoldGrowthRoom, fold.modes);
  RecordProperty("allowance", format_bytes(allowance));
  start(options);
  const v1::Session session = testing::create_session(*stub_, overlapping_fold_scene());
  ASSERT_TRUE(testing::compute_modes(*stub_, session.id(), kOverlappingFoldModes).status.ok());

  auto ctx = context();
  auto reader = stub_->Extrapolate(ctx.get(), overlapping_fold_request(session.id()));
  auto result = testing::read_all(*reader);
  ASSERT_EQ(result.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED)
      << result.status.error_message();
  const std::string& message = result.status.error_message();
  for (const std::string& part :
       {std::string("Extrapolate stopped at step "), std::string("contact's "),
        std::string("Hessian entries"), "more than the " + format_bytes(allowance) + " ",
        std::string("reservation could not grow by"), std::string("(--max-memory)"),
        "memory estimate of " + format_bytes(estimate), std::string("partial result")}) {
    EXPECT_NE(message.find(part), std::string::npos) << part << " in: " << message;
  }
  int steps = 0;
  for (const auto& event : result.events) {
    steps += event.has_step() ? 1 : 0;
    EXPECT_FALSE(event.has_summary());
  }
  RecordProperty("message", message);
  RecordProperty("steps", std::to_string(steps));
  EXPECT_GT(steps, 0);                      // the steps before reached the client
  EXPECT_LT(steps, kOverlappingFoldSteps);  // and the fold stopped
  EXPECT_TRUE(testing::eventually(
      [&] { return server_->server().memory_budget().reservations() == 0; }, 2s));
}

TEST_F(AdmissionService, TwoFoldsOutgrowingTheirEstimatesTogetherCannotOvercommitTheBudget) {
  // Two overlapping folds in flight together, each admitted with its reservation, under a
  // budget of both reservations and kFoldGrowthRoom: one worker, so the one that runs first
  // does so while the other, queued, holds its reservation. That one may grow only into the
  // room left, which its contact outgrows: it ends RESOURCE_EXHAUSTED naming the budget, and
  // its release leaves the other room to complete. (Without growth in the budget, each fold
  // took what its tenant's share left beside its own reservation: both completed, together
  // past the budget.)
  const OverlappingFoldMemory fold = overlapping_fold_memory();
  ServerOptions options = testing::test_options();
  options.service.workers = 1;
  options.service.max_memory_bytes = 2 * fold.reserved + kFoldGrowthRoom;
  ASSERT_LE(fold.modes, options.service.max_memory_bytes);
  start(options);
  const v1::Session a = testing::create_session(*stub_, overlapping_fold_scene());
  const v1::Session b = testing::create_session(*stub_, overlapping_fold_scene());
  for (const auto* session : {&a, &b}) {
    ASSERT_TRUE(testing::compute_modes(*stub_, session->id(), kOverlappingFoldModes).status.ok());
  }
  // Both are admitted at once: the test holds the whole budget (once the modes' computations
  // have given theirs back) until both wait for it.
  MemoryBudget& budget = server_->server().memory_budget();
  auto door =
      budget.reserve(budget.total(), "the test", std::chrono::steady_clock::now() + scaled(10s));
  ASSERT_TRUE(door.ok());
  const auto fold_of = [this](const std::string& id) {
    return std::async(std::launch::async, [this, id] {
      auto ctx = context(60s);
      auto reader = stub_->Extrapolate(ctx.get(), overlapping_fold_request(id));
      return testing::read_all(*reader);
    });
  };
  auto first = fold_of(a.id());
  auto second = fold_of(b.id());
  ASSERT_TRUE(testing::eventually([&] { return budget.waiting() == 2; }, 20s));
  door = Status(cancelled("opened"));
  const std::vector<testing::StreamResult<v1::ExtrapolateEvent>> results{first.get(), second.get()};
  int completed = 0;
  int stopped = 0;
  for (const auto& result : results) {
    int steps = 0;
    for (const auto& event : result.events) steps += event.has_step() ? 1 : 0;
    const std::string& message = result.status.error_message();
    if (result.status.ok()) {
      ++completed;
      EXPECT_EQ(steps, kOverlappingFoldSteps);
      continue;
    }
    ++stopped;
    RecordProperty("message", message);
    EXPECT_EQ(result.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << message;
    EXPECT_NE(message.find("reservation could not grow by"), std::string::npos) << message;
    EXPECT_NE(message.find("(--max-memory)"), std::string::npos) << message;
    EXPECT_GT(steps, 0);
    EXPECT_LT(steps, kOverlappingFoldSteps);
  }
  EXPECT_EQ(completed, 1);
  EXPECT_EQ(stopped, 1);
  EXPECT_LE(budget.peak_reserved(), budget.total());
  // Reservations and growth all went back with the computations.
  EXPECT_TRUE(testing::eventually(
      [&] { return budget.reserved() == 0 && budget.reservations() == 0; }, 2s));
}

TEST_F(AdmissionService, AFoldWhoseContactOutgrowsItsEstimateRunsOnWhereItsTenantHasMemory) {
  // The default budget leaves the same fold ample room beyond its estimate: it is not stopped.
  start(testing::test_options());
  const v1::Session session = testing::create_session(*stub_, overlapping_fold_scene());
  ASSERT_TRUE(testing::compute_modes(*stub_, session.id(), kOverlappingFoldModes).status.ok());
  auto ctx = context();
  auto reader = stub_->Extrapolate(ctx.get(), overlapping_fold_request(session.id()));
  auto result = testing::read_all(*reader);
  ASSERT_TRUE(result.status.ok()) << result.status.error_message();
  int steps = 0;
  for (const auto& event : result.events) steps += event.has_step() ? 1 : 0;
  EXPECT_EQ(steps, kOverlappingFoldSteps);
  EXPECT_TRUE(result.events.back().has_summary());
}

TEST_F(AdmissionService, WaitingForABusySessionIsCancellableAndHoldsNoWorker) {
  start(testing::test_options());
  const v1::Session session = testing::create_session(*stub_);
  auto state = server_->server().sessions().get(session.id());
  ASSERT_TRUE(state.ok());
  std::unique_lock busy((*state)->computation_mutex());  // another computation on the session
  const auto start_time = std::chrono::steady_clock::now();
  auto ctx = testing::expiring_context(300ms);
  auto reader = stub_->ComputeModes(ctx.get(), modes_request(session.id(), 20));
  const auto result = testing::read_all(*reader);
  EXPECT_EQ(result.status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  EXPECT_LT(std::chrono::steady_clock::now() - start_time, scaled(2s));
  // The waiting call never took a worker, and leaves nothing behind once its deadline passed.
  EXPECT_TRUE(
      testing::eventually([&] { return server_->server().running_computations() == 0; }, 2s));
  busy.unlock();
  EXPECT_TRUE(testing::compute_modes(*stub_, session.id(), 20).status.ok());
}

TEST_F(AdmissionService, ASheetOf320x320IsAdmittedWhereMemoryAllowsAndRefusedWhereNot) {
  // 103,041 vertices: the daemon's defaults take the mesh; the memory budget decides.
  constexpr int kCells = 320;
  constexpr int kModes = 20;
  const auto start_with_budget = [&](std::int64_t budget) {
    ServerOptions options = testing::test_options();
    options.service.max_vertices = ServiceOptions{}.max_vertices;
    options.service.limits.max_faces = AdmissionLimits{}.max_faces;
    options.service.max_memory_bytes = budget;
    start(options);
    return testing::create_session(*stub_, square_scene(kCells));
  };
  // Under 2 GiB the estimate fits: the call is admitted (its estimate reserved, its task
  // running), then cancelled so that the test does not compute it.
  const v1::Session fitting = start_with_budget(2 * kGibibyte);
  ASSERT_EQ(fitting.summary().vertex_count(), (kCells + 1) * (kCells + 1));
  MemoryBudget* budget = &server_->server().memory_budget();
  std::int64_t estimate = 0;
  {
    auto ctx = context(60s);
    auto reader = stub_->ComputeModes(ctx.get(), modes_request(fitting.id(), kModes));
    EXPECT_TRUE(testing::eventually(
        [&] {
          estimate = budget->reserved();
          return server_->server().running_computations() == 1 && estimate > 0;
        },
        20s));
    ctx->TryCancel();
    EXPECT_EQ(testing::read_all(*reader).status.error_code(), grpc::StatusCode::CANCELLED);
  }
  RecordProperty("estimate_bytes", std::to_string(estimate));
  ASSERT_GT(estimate, kGibibyte / 2);  // the mode solve's estimate, not a session build's
  ASSERT_LT(estimate, 2 * kGibibyte);
  EXPECT_TRUE(testing::eventually([&] { return budget->reserved() == 0; }, 30s));
  server_.reset();

  // Just under that estimate: refused at once, naming the estimate and the budget, never started.
  const std::int64_t small_budget = estimate - (std::int64_t{1} << 20);
  const v1::Session refused_session = start_with_budget(small_budget);
  const auto start_time = std::chrono::steady_clock::now();
  const grpc::Status refused = modes_call(*stub_, modes_request(refused_session.id(), kModes));
  EXPECT_LT(std::chrono::steady_clock::now() - start_time, scaled(1s));
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << refused.error_message();
  for (const std::string& part :
       {format_bytes(estimate), format_bytes(small_budget), std::string("--max-memory")}) {
    EXPECT_NE(refused.error_message().find(part), std::string::npos)
        << part << ": " << refused.error_message();
  }
  EXPECT_EQ(server_->server().running_computations(), 0);
  EXPECT_EQ(server_->server().memory_budget().reservations(), 0);
}

TEST_F(AdmissionService, ARequestThatWouldOvercommitWaitsWithoutStartingThenRuns) {
  const v1::Scene scene = square_scene(12);
  auto converted = scene::to_sheet_spec(scene, "");
  ASSERT_TRUE(converted.ok());
  auto sheet = Sheet::create(converted->spec);
  ASSERT_TRUE(sheet.ok());
  ModeOptions modes;
  modes.count = 20;
  const std::int64_t estimate = mode_solve_bytes(sheet_size(*sheet), modes);
  ServerOptions options = testing::test_options();
  options.service.max_memory_bytes = estimate + estimate / 2;  // one such computation at a time
  start(options);
  const v1::Session session = testing::create_session(*stub_, scene);
  MemoryBudget& budget = server_->server().memory_budget();
  // Another computation in flight holds as much.
  auto in_flight =
      budget.reserve(estimate, "another computation", std::chrono::steady_clock::now());
  ASSERT_TRUE(in_flight.ok());
  auto call = std::async(std::launch::async,
                         [&] { return testing::compute_modes(*stub_, session.id(), 20).status; });
  ASSERT_TRUE(testing::eventually([&] { return server_->server().calls_in_flight() == 1; }, 5s));
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(call.wait_for(0s), std::future_status::timeout);  // waiting...
  EXPECT_EQ(server_->server().running_computations(), 0);     // ...and never started
  EXPECT_EQ(budget.reservations(), 1);
  in_flight = Status(cancelled("finished"));
  const grpc::Status status = call.get();
  EXPECT_TRUE(status.ok()) << status.error_message();
  EXPECT_TRUE(testing::eventually([&] { return budget.reserved() == 0; }, 2s));
}

TEST_F(AdmissionService, AStalledReaderHoldsNoWorkerAndGetsEveryStepWhenItReadsAgain) {
  constexpr int kSteps = 600;
  constexpr int kSmallWindow = 64 << 10;
  ServerOptions options = testing::test_options();
  options.service.workers = 1;                // the stalled stream's worker is the only one
  options.service.stream_idle_timeout = 0ms;  // never given up on: the reader comes back
  start(options);
  const v1::Session session = testing::create_session(*stub_, square_scene(60));
  ASSERT_TRUE(testing::compute_modes(*stub_, session.id(), 20).status.ok());
  auto request = testing::extrapolate_request(session.id(), 6, 90, kSteps);
  request.set_method(v1::EXTRAPOLATION_METHOD_LINEAR);
  request.set_positions_every(1);  // ~90 KB a step, more than the connection's window
  grpc::ChannelArguments own_connection;
  own_connection.SetInt("modalfold.test.connection", 1);
  // The window stays small, so the stream stalls soon.
  own_connection.SetInt(GRPC_ARG_HTTP2_BDP_PROBE, 0);
  own_connection.SetInt(GRPC_ARG_HTTP2_STREAM_LOOKAHEAD_BYTES, kSmallWindow);
  auto stalled_stub = v1::ModalFold::NewStub(grpc::CreateCustomChannel(
      server_->target(), grpc::InsecureChannelCredentials(), own_connection));
  // One attempt: returns how many steps' positions the stalled reader lost.
  const auto stall_once = [&]() -> int {
    auto stalled_ctx = context(60s);
    auto stalled = stalled_stub->Extrapolate(stalled_ctx.get(), request);
    // Nobody reads it. Its computation still runs to its end and frees the one worker...
    EXPECT_TRUE(
        testing::eventually([&] { return server_->server().running_computations() == 1; }, 10s));
    EXPECT_TRUE(
        testing::eventually([&] { return server_->server().running_computations() == 0; }, 20s));
    // ...so another client's computation is not delayed behind it.
    const v1::Session other = testing::create_session(*stub_);
    const auto start_time = std::chrono::steady_clock::now();
    const auto result = testing::compute_modes(*stub_, other.id(), 20);
    EXPECT_TRUE(result.status.ok()) << result.status.error_message();
    EXPECT_LT(std::chrono::steady_clock::now() - start_time, scaled(5s));
    EXPECT_EQ(server_->server().calls_in_flight(), 1);  // the stalled stream is still open
    // The reader comes back: every step arrives in order, the intermediate ones past the
    // buffer without their positions (and saying so), the last with them, then the summary.
    std::vector<v1::Step> steps;
    bool completed = false;
    v1::ExtrapolateEvent event;
    while (stalled->Read(&event)) {
      if (event.has_step()) steps.push_back(event.step());
      if (event.has_summary()) completed = event.summary().completed();
    }
    const grpc::Status status = stalled->Finish();
    EXPECT_TRUE(status.ok()) << status.error_message();
    EXPECT_TRUE(completed);
    EXPECT_EQ(steps.size(), static_cast<std::size_t>(kSteps));
    if (steps.size() != static_cast<std::size_t>(kSteps)) return 0;
    int dropped = 0;
    for (int i = 0; i < kSteps; ++i) {
      EXPECT_EQ(steps[i].step(), i + 1);
      EXPECT_NE(steps[i].has_positions(), steps[i].positions_dropped()) << i;
      dropped += steps[i].positions_dropped() ? 1 : 0;
    }
    EXPECT_TRUE(steps.back().has_positions());
    return dropped;
  };
  // Now and then the client's transport takes in far more than its window before the
  // server's writes block: then nothing stalled and the attempt proves nothing, so a few
  // attempts make one that stalls (dropped > 0) all but certain.
  constexpr int kAttempts = 3;
  int dropped = 0;
  for (int attempt = 0; attempt < kAttempts && dropped == 0; ++attempt) dropped = stall_once();
  EXPECT_GT(dropped, 0);
  EXPECT_TRUE(
      testing::eventually([&] { return server_->server().memory_budget().reserved() == 0; }, 2s));
}

TEST_F(AdmissionService, AReaderThatAsksForEveryPositionGetsThemAllAtItsOwnPace) {
  constexpr int kSteps = 120;
  ServerOptions options = testing::test_options();
  options.service.stream_idle_timeout = 0ms;
  start(options);
  const v1::Session session = testing::create_session(*stub_, square_scene(60));
  ASSERT_TRUE(testing::compute_modes(*stub_, session.id(), 20).status.ok());
  auto request = testing::extrapolate_request(session.id(), 6, 90, kSteps);
  request.set_method(v1::EXTRAPOLATION_METHOD_LINEAR);
  request.set_positions_every(1);
  request.set_every_position(true);
  grpc::ChannelArguments small_window;
  small_window.SetInt(GRPC_ARG_HTTP2_BDP_PROBE, 0);
  small_window.SetInt(GRPC_ARG_HTTP2_STREAM_LOOKAHEAD_BYTES, 64 << 10);
  auto slow_stub = v1::ModalFold::NewStub(grpc::CreateCustomChannel(
      server_->target(), grpc::InsecureChannelCredentials(), small_window));
  auto ctx = context(60s);
  auto reader = slow_stub->Extrapolate(ctx.get(), request);
  // The reader pauses, the computation waits for it; every step's positions arrive once it
  // reads (without every_position a stalled reader loses them, as above).
  ASSERT_TRUE(
      testing::eventually([&] { return server_->server().running_computations() == 1; }, 10s));
  std::this_thread::sleep_for(1s);
  int with_positions = 0;
  v1::ExtrapolateEvent event;
  while (reader->Read(&event)) {
    if (!event.has_step()) continue;
    EXPECT_FALSE(event.step().positions_dropped()) << event.step().step();
    with_positions += event.step().has_positions() ? 1 : 0;
  }
  EXPECT_TRUE(reader->Finish().ok());
  EXPECT_EQ(with_positions, kSteps);
}

TEST_F(AdmissionService, AClientThatStopsReadingDoesNotDelayAnother) {
  ServerOptions options = testing::test_options();
  options.service.workers = 2;
  options.service.stream_idle_timeout = 500ms;
  start(options);
  // Two clients fold big sheets, positions at every step, and never read: without the
  // watchdog their streams fill, their workers block for good and the pool is stuck.
  // Each on a connection of its own (HTTP/2 flow control is per connection too).
  struct Stalled {
    grpc::ClientContext context;
    std::unique_ptr<v1::ModalFold::Stub> stub;
    std::unique_ptr<grpc::ClientReader<v1::ExtrapolateEvent>> reader;
  };
  std::vector<std::unique_ptr<Stalled>> stalled;
  for (int i = 0; i < 2; ++i) {
    const v1::Session session = testing::create_session(*stub_, square_scene(60));
    ASSERT_TRUE(testing::compute_modes(*stub_, session.id(), 20).status.ok());
    auto request = testing::extrapolate_request(session.id(), 6, 90, 5000);
    request.set_method(v1::EXTRAPOLATION_METHOD_LINEAR);
    request.set_positions_every(1);
    auto call = std::make_unique<Stalled>();
    grpc::ChannelArguments own_connection;
    own_connection.SetInt("modalfold.test.connection", i);
    call->stub = v1::ModalFold::NewStub(grpc::CreateCustomChannel(
        server_->target(), grpc::InsecureChannelCredentials(), own_connection));
    call->reader = call->stub->Extrapolate(&call->context, request);
    stalled.push_back(std::move(call));
  }
  std::this_thread::sleep_for(200ms);  // both are streaming into full windows now
  const v1::Session other = testing::create_session(*stub_);
  const auto start_time = std::chrono::steady_clock::now();
  auto ctx = context(15s);
  auto reader = stub_->ComputeModes(ctx.get(), modes_request(other.id(), 20));
  const auto result = testing::read_all(*reader);
  EXPECT_TRUE(result.status.ok()) << result.status.error_message();
  EXPECT_LT(std::chrono::steady_clock::now() - start_time, scaled(5s));
  // The server gives up on both: their computations stop though nobody cancelled them.
  EXPECT_TRUE(
      testing::eventually([&] { return server_->server().running_computations() == 0; }, 10s));
  for (auto& call : stalled) {
    v1::ExtrapolateEvent event;
    bool completed = false;
    while (call->reader->Read(&event)) completed = completed || event.has_summary();
    EXPECT_FALSE(completed);
    EXPECT_EQ(call->reader->Finish().error_code(), grpc::StatusCode::CANCELLED);
  }
}

}  // namespace
}  // namespace modalfold::server
