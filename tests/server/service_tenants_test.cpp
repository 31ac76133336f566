// Tenants end to end (--auth-tokens): neither of two tenants sees or touches the other's
// sessions and jobs, and each tenant's quotas hold for it alone, next to the server-wide
// memory budget of admission control.

#include <gtest/gtest.h>

#include <fstream>
#include <future>
#include <thread>

#include "core/model/sheet.h"
#include "scene/scene_convert.h"
#include "server/memory_budget.h"
#include "server/memory_estimate.h"
#include "test_server.h"

namespace modalfold::server {
namespace {

using namespace std::chrono_literals;

constexpr char kAlice[] = "Bearer alice-token-0123456789";
constexpr char kBob[] = "Bearer bob-token-9876543210";
constexpr char kCarol[] = "Bearer carol-token-5555555555";
/// A design job this long runs far longer than any test unless cancelled.
constexpr int kEndlessJobIterations = 100000;

std::unique_ptr<grpc::ClientContext> as(const char* authorization,
                                        std::chrono::milliseconds timeout = 30s) {
  auto ctx = testing::context(timeout);
  ctx->AddMetadata("authorization", authorization);
  return ctx;
}

/// The sheet of the memory tests, and compute_modes' count.
constexpr int kTenantSheetCells = 12;
constexpr int kModesCount = 8;

/// ComputeModes' memory estimate for `count` modes of the kCells sheet.
std::int64_t modes_estimate(int count) {
  auto converted = scene::to_sheet_spec(testing::small_scene(kTenantSheetCells), "");
  EXPECT_TRUE(converted.ok());
  auto sheet = Sheet::create(converted->spec);
  EXPECT_TRUE(sheet.ok());
  ModeOptions modes;
  modes.count = count;
  return mode_solve_bytes(sheet_size(*sheet), modes);
}

class ServiceTenants : public ::testing::Test {
 protected:
  ServerOptions options(const testing::TempDir& dir) {
    std::ofstream(dir.path() / "tenants") << "# name token\n"
                                          << "alice alice-token-0123456789\n\n"
                                          << "bob   bob-token-9876543210\n"
                                          << "carol carol-token-5555555555\n";
    ServerOptions o = testing::test_options();
    o.service.auth_tokens_file = (dir.path() / "tenants").string();
    // One worker, which Busy below occupies: the design jobs started meanwhile stay queued
    // (in flight, not done) for as long as a test needs them to.
    o.service.workers = 1;
    // Above the default --max-design-iterations, which would refuse start_job's jobs.
    o.service.limits.max_design_iterations = kEndlessJobIterations;
    return o;
  }

  /// A long extrapolation of `who`'s (carol's unless said) on a worker, cancelled when the
  /// object goes.
  class Busy {
   public:
    Busy(ServiceTenants& test, testing::TestServer& server, v1::ModalFold::Stub& stub,
         const char* who = kCarol)
        : ctx_(as(who, 120s)) {
      // The sheet of ServiceFlow's cancellation tests: 5000 steps run for many seconds.
      const std::string session = test.create(stub, who, nullptr, 6).id();
      reader_ = std::thread([this, &stub, session] {
        auto stream =
            stub.Extrapolate(ctx_.get(), testing::extrapolate_request(session, 6, 90, 5000));
        v1::ExtrapolateEvent event;
        while (stream->Read(&event)) {
        }
        stream->Finish();
      });
      EXPECT_TRUE(
          testing::eventually([&] { return server.server().running_computations() == 1; }, 10s));
    }
    ~Busy() { stop(); }
    void stop() {
      if (!reader_.joinable()) return;
      ctx_->TryCancel();
      reader_.join();
    }

   private:
    std::unique_ptr<grpc::ClientContext> ctx_;
    std::thread reader_;
  };

  v1::Session create(v1::ModalFold::Stub& stub, const char* who, grpc::Status* status = nullptr,
                     int cells = 3) {
    v1::CreateSessionRequest request;
    *request.mutable_scene() = testing::small_scene(cells);
    v1::Session session;
    const grpc::Status s = stub.CreateSession(as(who).get(), request, &session);
    if (status != nullptr) {
      *status = s;
    } else {
      EXPECT_TRUE(s.ok()) << s.error_message();
    }
    return session;
  }

  /// A design job that runs far longer than the test unless cancelled (kEndlessJobIterations).
  grpc::Status start_job(v1::ModalFold::Stub& stub, const char* who, const std::string& session,
                         v1::Job* job) {
    v1::StartDesignJobRequest request;
    request.set_session_id(session);
    request.mutable_spec()->add_modes(6);
    v1::SphereTarget* sphere = request.mutable_spec()->mutable_objective()->mutable_sphere();
    for (int a = 0; a < 3; ++a) sphere->add_center(0);
    sphere->set_radius(0.05);
    request.mutable_spec()->set_max_iterations(kEndlessJobIterations);
    return stub.StartDesignJob(as(who).get(), request, job);
  }

  grpc::Status compute_modes(v1::ModalFold::Stub& stub, const char* who, const std::string& id) {
    v1::ComputeModesRequest request;
    request.set_session_id(id);
    request.set_count(kModesCount);
    auto ctx = as(who);
    return testing::read_all(*stub.ComputeModes(ctx.get(), request)).status;
  }
};

TEST_F(ServiceTenants, NeitherSeesNorTouchesTheOthersSessionsAndJobs) {
  testing::TempDir dir;
  auto server = testing::TestServer::start(options(dir));
  ASSERT_NE(server, nullptr);
  auto stub = server->stub();
  const v1::Session session = create(*stub, kAlice);
  Busy busy(*this, *server, *stub);
  v1::Job job;
  ASSERT_TRUE(start_job(*stub, kAlice, session.id(), &job).ok());

  // Bob: every call naming alice's session or job is NOT_FOUND; lists are empty.
  v1::GetSessionRequest get_session;
  get_session.set_session_id(session.id());
  v1::Session fetched;
  EXPECT_EQ(stub->GetSession(as(kBob).get(), get_session, &fetched).error_code(),
            grpc::StatusCode::NOT_FOUND);
  v1::ListSessionsResponse sessions;
  ASSERT_TRUE(stub->ListSessions(as(kBob).get(), {}, &sessions).ok());
  EXPECT_EQ(sessions.sessions_size(), 0);
  v1::DeleteSessionRequest delete_session;
  delete_session.set_session_id(session.id());
  v1::DeleteSessionResponse deleted;
  EXPECT_EQ(stub->DeleteSession(as(kBob).get(), delete_session, &deleted).error_code(),
            grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(compute_modes(*stub, kBob, session.id()).error_code(), grpc::StatusCode::NOT_FOUND);
  v1::Job bobs_job;
  EXPECT_EQ(start_job(*stub, kBob, session.id(), &bobs_job).error_code(),
            grpc::StatusCode::NOT_FOUND);

  v1::GetJobRequest get_job;
  get_job.set_job_id(job.id());
  v1::Job seen;
  EXPECT_EQ(stub->GetJob(as(kBob).get(), get_job, &seen).error_code(), grpc::StatusCode::NOT_FOUND);
  for (const std::string& of_session : {std::string(), session.id()}) {
    v1::ListJobsRequest list;
    list.set_session_id(of_session);
    v1::ListJobsResponse jobs;
    ASSERT_TRUE(stub->ListJobs(as(kBob).get(), list, &jobs).ok());
    EXPECT_EQ(jobs.jobs_size(), 0);
  }
  v1::CancelJobRequest cancel;
  cancel.set_job_id(job.id());
  EXPECT_EQ(stub->CancelJob(as(kBob).get(), cancel, &seen).error_code(),
            grpc::StatusCode::NOT_FOUND);
  v1::WatchJobRequest watch;
  watch.set_job_id(job.id());
  auto watch_ctx = as(kBob);
  EXPECT_EQ(testing::read_all(*stub->WatchJob(watch_ctx.get(), watch)).status.error_code(),
            grpc::StatusCode::NOT_FOUND);
  v1::DeleteJobRequest delete_job;
  delete_job.set_job_id(job.id());
  v1::DeleteJobResponse job_deleted;
  EXPECT_EQ(stub->DeleteJob(as(kBob).get(), delete_job, &job_deleted).error_code(),
            grpc::StatusCode::NOT_FOUND);

  // Alice still has both, untouched; a token that is no tenant's gets nothing.
  ASSERT_TRUE(stub->GetSession(as(kAlice).get(), get_session, &fetched).ok());
  ASSERT_TRUE(stub->GetJob(as(kAlice).get(), get_job, &seen).ok());
  EXPECT_EQ(seen.state(), v1::JOB_STATE_QUEUED) << seen.error();
  ASSERT_TRUE(stub->ListSessions(as(kAlice).get(), {}, &sessions).ok());
  EXPECT_EQ(sessions.sessions_size(), 1);
  EXPECT_EQ(stub->GetSession(as("Bearer carol").get(), get_session, &fetched).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  // Alice deletes her job: cancelled and gone.
  ASSERT_TRUE(stub->DeleteJob(as(kAlice).get(), delete_job, &job_deleted).ok());
  EXPECT_EQ(stub->GetJob(as(kAlice).get(), get_job, &seen).error_code(),
            grpc::StatusCode::NOT_FOUND);
}

TEST_F(ServiceTenants, SessionQuotaIsPerTenant) {
  testing::TempDir dir;
  ServerOptions o = options(dir);
  o.service.max_sessions_per_tenant = 2;
  auto server = testing::TestServer::start(o);
  ASSERT_NE(server, nullptr);
  auto stub = server->stub();
  create(*stub, kAlice);
  create(*stub, kAlice);
  grpc::Status third;
  create(*stub, kAlice, &third);
  EXPECT_EQ(third.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(third.error_message().find("tenant alice"), std::string::npos) << third.error_message();
  create(*stub, kBob);
  create(*stub, kBob);
}

TEST_F(ServiceTenants, JobAndComputationQuotasArePerTenant) {
  testing::TempDir dir;
  ServerOptions o = options(dir);
  o.service.max_queued_jobs_per_tenant = 1;
  o.service.max_computations_per_tenant = 1;
  auto server = testing::TestServer::start(o);
  ASSERT_NE(server, nullptr);
  auto stub = server->stub();
  const v1::Session alices = create(*stub, kAlice);
  const v1::Session bobs = create(*stub, kBob);
  Busy busy(*this, *server, *stub);
  v1::Job job;
  ASSERT_TRUE(start_job(*stub, kAlice, alices.id(), &job).ok());
  // Alice's one computation is in flight: a second job and a modes call are refused...
  v1::Job second;
  const grpc::Status refused_job = start_job(*stub, kAlice, alices.id(), &second);
  EXPECT_EQ(refused_job.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(refused_job.error_message().find("alice"), std::string::npos);
  const grpc::Status refused_modes = compute_modes(*stub, kAlice, alices.id());
  EXPECT_EQ(refused_modes.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(refused_modes.error_message().find("computations in flight"), std::string::npos)
      << refused_modes.error_message();
  // ...while Bob's quota is his own.
  v1::Job bobs_job;
  ASSERT_TRUE(start_job(*stub, kBob, bobs.id(), &bobs_job).ok());
  v1::CancelJobRequest cancel;
  cancel.set_job_id(bobs_job.id());
  ASSERT_TRUE(stub->CancelJob(as(kBob).get(), cancel, &bobs_job).ok());
  // Once alice's queued job is cancelled her slot is free again at once, though the worker is
  // still busy: she can start another.
  cancel.set_job_id(job.id());
  ASSERT_TRUE(stub->CancelJob(as(kAlice).get(), cancel, &job).ok());
  ASSERT_TRUE(start_job(*stub, kAlice, alices.id(), &job).ok());
  cancel.set_job_id(job.id());
  ASSERT_TRUE(stub->CancelJob(as(kAlice).get(), cancel, &job).ok());
  busy.stop();
  EXPECT_TRUE(
      testing::eventually([&] { return compute_modes(*stub, kAlice, alices.id()).ok(); }, 20s));
  EXPECT_TRUE(compute_modes(*stub, kBob, bobs.id()).ok());
}

TEST_F(ServiceTenants, AComputationsQuotaOfItsOwnHoldsForThatTenantAlone) {
  testing::TempDir dir;
  ServerOptions o = options(dir);
  std::ofstream(dir.path() / "own") << "alice alice-token-0123456789 computations=1\n"
                                    << "bob bob-token-9876543210\n";
  o.service.auth_tokens_file = (dir.path() / "own").string();
  o.service.workers = 2;  // alice's extrapolation on one, bob's calls on the other
  auto server = testing::TestServer::start(o);
  ASSERT_NE(server, nullptr);
  auto stub = server->stub();
  const v1::Session alices = create(*stub, kAlice);
  const v1::Session bobs = create(*stub, kBob);
  Busy alices_computation(*this, *server, *stub, kAlice);
  // Alice's one computation is in flight: her next is refused at once, naming her quota...
  const grpc::Status refused = compute_modes(*stub, kAlice, alices.id());
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  for (const std::string part :
       {"tenant alice has 1 computations in flight", "computations= in --auth-tokens"}) {
    EXPECT_NE(refused.error_message().find(part), std::string::npos)
        << part << ": " << refused.error_message();
  }
  v1::Job second;
  EXPECT_EQ(start_job(*stub, kAlice, alices.id(), &second).error_code(),
            grpc::StatusCode::RESOURCE_EXHAUSTED);
  // ...while bob, with no quota of his own (nor a flag's), runs several at once.
  v1::Job bobs_job;
  ASSERT_TRUE(start_job(*stub, kBob, bobs.id(), &bobs_job).ok());
  const grpc::Status bobs_modes = compute_modes(*stub, kBob, bobs.id());
  EXPECT_TRUE(bobs_modes.ok()) << bobs_modes.error_message();
  v1::CancelJobRequest cancel;
  cancel.set_job_id(bobs_job.id());
  ASSERT_TRUE(stub->CancelJob(as(kBob).get(), cancel, &bobs_job).ok());
  // Alice's extrapolation stops within an iteration and gives her slot back.
  alices_computation.stop();
  EXPECT_TRUE(
      testing::eventually([&] { return compute_modes(*stub, kAlice, alices.id()).ok(); }, 20s));
}

TEST_F(ServiceTenants, AQueuedJobsQuotaOfItsOwnHoldsForThatTenantAlone) {
  testing::TempDir dir;
  ServerOptions o = options(dir);
  constexpr int kBobsQueuedJobs = 2;
  std::ofstream(dir.path() / "own")
      << "alice alice-token-0123456789\n"
      << "bob bob-token-9876543210 queued-jobs=" << kBobsQueuedJobs << "\n"
      << "carol carol-token-5555555555\n"
      << "dave dave-token-3141592653 computations=1\n";
  o.service.auth_tokens_file = (dir.path() / "own").string();
  constexpr int kQueuePlaces = 8;
  o.service.max_queued_jobs = kQueuePlaces;
  auto server = testing::TestServer::start(o);
  ASSERT_NE(server, nullptr);
  auto stub = server->stub();
  const v1::Session alices = create(*stub, kAlice);
  const v1::Session bobs = create(*stub, kBob);
  constexpr char kDave[] = "Bearer dave-token-3141592653";
  const v1::Session daves = create(*stub, kDave);
  Busy busy(*this, *server, *stub);  // the one worker: every job below stays queued
  std::vector<std::pair<const char*, std::string>> started;
  const auto start = [&](const char* who, const std::string& session) {
    v1::Job job;
    const grpc::Status status = start_job(*stub, who, session, &job);
    if (status.ok()) started.emplace_back(who, job.id());
    return status;
  };
  for (int i = 0; i < kBobsQueuedJobs; ++i) ASSERT_TRUE(start(kBob, bobs.id()).ok()) << i;
  const grpc::Status refused = start(kBob, bobs.id());
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  for (const std::string part :
       {"tenant bob has 2 jobs queued or running", "queued-jobs= in --auth-tokens"}) {
    EXPECT_NE(refused.error_message().find(part), std::string::npos)
        << part << ": " << refused.error_message();
  }
  // Alice has no quota of her own (nor a flag's): more queued jobs than bob may have.
  for (int i = 0; i <= kBobsQueuedJobs; ++i) ASSERT_TRUE(start(kAlice, alices.id()).ok()) << i;
  v1::CancelJobRequest cancel;
  for (const auto& [who, id] : started) {
    cancel.set_job_id(id);
    v1::Job job;
    ASSERT_TRUE(stub->CancelJob(as(who).get(), cancel, &job).ok());
  }
  // Cancelled queued jobs leave the queue and give their slot back at once: with no worker
  // free, many start+cancel cycles of dave's (one computation at a time) never find the
  // queue full nor his slot taken.
  for (int i = 0; i < 3 * kQueuePlaces; ++i) {
    v1::Job job;
    const grpc::Status status = start_job(*stub, kDave, daves.id(), &job);
    ASSERT_TRUE(status.ok()) << i << ": " << status.error_message();
    cancel.set_job_id(job.id());
    ASSERT_TRUE(stub->CancelJob(as(kDave).get(), cancel, &job).ok());
    EXPECT_EQ(job.state(), v1::JOB_STATE_CANCELLED);
  }
  // Bob's quota is free again too.
  EXPECT_TRUE(start(kBob, bobs.id()).ok());
  busy.stop();
}

TEST_F(ServiceTenants, StartCancelCyclesKeepRecordsAndDiskUnderTheCap) {
  testing::TempDir dir;
  ServerOptions o = options(dir);
  o.service.data_dir = dir.str();
  o.service.max_jobs_per_tenant = 3;
  constexpr int kCycles = 12;
  const auto job_files = [&] {
    std::size_t n = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir.path() / "jobs")) {
      n += entry.path().extension() == ".pb";
    }
    return n;
  };
  std::string session_id;
  {
    auto server = testing::TestServer::start(o);
    ASSERT_NE(server, nullptr);
    auto stub = server->stub();
    session_id = create(*stub, kAlice).id();
    for (int i = 0; i < kCycles; ++i) {
      v1::Job job;
      ASSERT_TRUE(start_job(*stub, kAlice, session_id, &job).ok()) << i;
      v1::CancelJobRequest cancel;
      cancel.set_job_id(job.id());
      ASSERT_TRUE(stub->CancelJob(as(kAlice).get(), cancel, &job).ok());
      v1::WatchJobRequest watch;
      watch.set_job_id(job.id());
      auto ctx = as(kAlice);
      ASSERT_TRUE(testing::read_all(*stub->WatchJob(ctx.get(), watch)).status.ok());
      v1::ListJobsResponse jobs;
      ASSERT_TRUE(stub->ListJobs(as(kAlice).get(), {}, &jobs).ok());
      EXPECT_LE(jobs.jobs_size(), 3) << i;
      EXPECT_LE(job_files(), 3u) << i;
    }
  }
  auto server = testing::TestServer::start(o);
  ASSERT_NE(server, nullptr);
  auto stub = server->stub();
  v1::ListJobsResponse jobs;
  ASSERT_TRUE(stub->ListJobs(as(kAlice).get(), {}, &jobs).ok());
  EXPECT_EQ(jobs.jobs_size(), 3);
  EXPECT_EQ(job_files(), 3u);
  // The owner survived the restart: bob still sees none of them, nor the session.
  ASSERT_TRUE(stub->ListJobs(as(kBob).get(), {}, &jobs).ok());
  EXPECT_EQ(jobs.jobs_size(), 0);
  v1::GetSessionRequest get;
  get.set_session_id(session_id);
  v1::Session session;
  EXPECT_EQ(stub->GetSession(as(kBob).get(), get, &session).error_code(),
            grpc::StatusCode::NOT_FOUND);
  EXPECT_TRUE(stub->GetSession(as(kAlice).get(), get, &session).ok());
}

TEST_F(ServiceTenants, AComputationWaitingForMemoryHoldsItsTenantsSlot) {
  const std::int64_t estimate = modes_estimate(kModesCount);
  testing::TempDir dir;
  ServerOptions o = options(dir);
  o.service.max_computations_per_tenant = 1;
  o.service.max_memory_bytes = estimate + estimate / 2;  // one such computation at a time
  auto server = testing::TestServer::start(o);
  ASSERT_NE(server, nullptr);
  auto stub = server->stub();
  const v1::Session alices = create(*stub, kAlice, nullptr, kTenantSheetCells);
  const v1::Session alices_other = create(*stub, kAlice, nullptr, kTenantSheetCells);
  const v1::Session bobs = create(*stub, kBob, nullptr, kTenantSheetCells);
  MemoryBudget& budget = server->server().memory_budget();
  // Another computation in flight holds the room: alice's call waits for memory...
  auto in_flight =
      budget.reserve(estimate, "another computation", std::chrono::steady_clock::now());
  ASSERT_TRUE(in_flight.ok());
  auto alice_waits =
      std::async(std::launch::async, [&] { return compute_modes(*stub, kAlice, alices.id()); });
  ASSERT_TRUE(testing::eventually([&] { return server->server().calls_in_flight() == 1; }, 5s));
  // ...holding her one slot, so her next call is refused at once, not queued for memory;
  const grpc::Status refused = compute_modes(*stub, kAlice, alices_other.id());
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(refused.error_message().find("computations in flight"), std::string::npos)
      << refused.error_message();
  // bob's slot is his own: his call waits for memory too.
  auto bob_waits =
      std::async(std::launch::async, [&] { return compute_modes(*stub, kBob, bobs.id()); });
  ASSERT_TRUE(testing::eventually([&] { return server->server().calls_in_flight() == 2; }, 5s));
  EXPECT_EQ(server->server().running_computations(), 0);
  EXPECT_EQ(alice_waits.wait_for(0s), std::future_status::timeout);
  in_flight = Status(cancelled("finished"));
  const grpc::Status alice_done = alice_waits.get();
  EXPECT_TRUE(alice_done.ok()) << alice_done.error_message();
  const grpc::Status bob_done = bob_waits.get();
  EXPECT_TRUE(bob_done.ok()) << bob_done.error_message();
  // Every reservation and slot is back: alice's other session computes now.
  EXPECT_TRUE(testing::eventually([&] { return budget.reserved() == 0; }, 2s));
  EXPECT_TRUE(compute_modes(*stub, kAlice, alices_other.id()).ok());
}

TEST_F(ServiceTenants, MemoryShareHoldsPerTenant) {
  const std::int64_t estimate = modes_estimate(kModesCount);
  testing::TempDir dir;
  ServerOptions o = options(dir);
  o.service.workers = 2;
  // The budget holds four such computations; each tenant's share one and a half.
  o.service.max_memory_bytes = 4 * estimate;
  o.service.tenant_memory_share_bytes = estimate + estimate / 2;
  auto server = testing::TestServer::start(o);
  ASSERT_NE(server, nullptr);
  auto stub = server->stub();
  const v1::Session alices = create(*stub, kAlice, nullptr, kTenantSheetCells);
  const v1::Session bobs = create(*stub, kBob, nullptr, kTenantSheetCells);
  MemoryBudget& budget = server->server().memory_budget();
  ASSERT_EQ(budget.tenant_share(), estimate + estimate / 2);

  // A request over the whole share is refused at once, naming its estimate, the share and
  // the budget, though the budget could hold it.
  constexpr int kManyModes = 200;
  const std::int64_t big_estimate = modes_estimate(kManyModes);
  ASSERT_GT(big_estimate, budget.tenant_share());
  ASSERT_LT(big_estimate, budget.total());
  v1::ComputeModesRequest big;
  big.set_session_id(alices.id());
  big.set_count(kManyModes);
  auto big_ctx = as(kAlice);
  const grpc::Status refused = testing::read_all(*stub->ComputeModes(big_ctx.get(), big)).status;
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  for (const std::string& part : {std::string("tenant alice's share"), format_bytes(big_estimate),
                                  format_bytes(budget.tenant_share()), format_bytes(budget.total()),
                                  std::string("--tenant-memory-share")}) {
    EXPECT_NE(refused.error_message().find(part), std::string::npos)
        << part << ": " << refused.error_message();
  }

  // Alice's other computation in flight holds most of her share: her call waits...
  auto alices_other = budget.reserve(estimate, MemoryClaim{"alice's other computation", "alice"},
                                     std::chrono::steady_clock::now());
  ASSERT_TRUE(alices_other.ok());
  auto alice_waits =
      std::async(std::launch::async, [&] { return compute_modes(*stub, kAlice, alices.id()); });
  ASSERT_TRUE(testing::eventually([&] { return server->server().calls_in_flight() == 1; }, 5s));
  // ...while bob's, in the same budget, runs to its end.
  const grpc::Status bob_done = compute_modes(*stub, kBob, bobs.id());
  EXPECT_TRUE(bob_done.ok()) << bob_done.error_message();
  EXPECT_TRUE(
      testing::eventually([&] { return server->server().running_computations() == 0; }, 2s));
  EXPECT_EQ(alice_waits.wait_for(0s), std::future_status::timeout);  // still waiting, not running
  EXPECT_EQ(server->server().calls_in_flight(), 1);
  alices_other = Status(cancelled("finished"));
  const grpc::Status alice_done = alice_waits.get();
  EXPECT_TRUE(alice_done.ok()) << alice_done.error_message();
  EXPECT_TRUE(testing::eventually([&] { return budget.reserved() == 0; }, 2s));
}

TEST_F(ServiceTenants, QuotasOfTheirOwnInTheTokensFileOverrideTheFlagsForThatTenant) {
  const std::int64_t estimate = modes_estimate(kModesCount);
  constexpr int kManyModes = 200;
  const std::int64_t big_estimate = modes_estimate(kManyModes);
  testing::TempDir dir;
  ServerOptions o = options(dir);
  // Alice: one session and a memory share below the big request's estimate. Bob: the flags'.
  std::ofstream(dir.path() / "own")
      << "alice alice-token-0123456789 sessions=1 memory-share=" << (big_estimate - 1) << "\n"
      << "bob bob-token-9876543210\n"
      << "carol carol-token-5555555555 computations=0 sessions=3\n";
  o.service.auth_tokens_file = (dir.path() / "own").string();
  o.service.max_sessions_per_tenant = 2;
  o.service.max_memory_bytes = 4 * big_estimate;
  auto server = testing::TestServer::start(o);
  ASSERT_NE(server, nullptr);
  auto stub = server->stub();
  MemoryBudget& budget = server->server().memory_budget();
  EXPECT_EQ(budget.share_of("alice"), big_estimate - 1);
  EXPECT_EQ(budget.share_of("bob"), budget.total());
  ASSERT_GT(budget.share_of("alice"), estimate);

  // Sessions: alice's own cap of 1, bob the flag's 2, carol her own 3.
  const v1::Session alices = create(*stub, kAlice, nullptr, kTenantSheetCells);
  grpc::Status second;
  create(*stub, kAlice, &second);
  EXPECT_EQ(second.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(second.error_message().find("tenant alice has 1 sessions"), std::string::npos)
      << second.error_message();
  const v1::Session bobs = create(*stub, kBob, nullptr, kTenantSheetCells);
  create(*stub, kBob);
  grpc::Status bobs_third;
  create(*stub, kBob, &bobs_third);
  EXPECT_EQ(bobs_third.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  for (int i = 0; i < 3; ++i) create(*stub, kCarol);

  // Memory: the big request is over alice's own share (refused, naming it) and within bob's.
  v1::ComputeModesRequest big;
  big.set_count(kManyModes);
  big.set_session_id(alices.id());
  auto alice_ctx = as(kAlice);
  const grpc::Status refused = testing::read_all(*stub->ComputeModes(alice_ctx.get(), big)).status;
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  for (const std::string& part :
       {std::string("tenant alice's share is ") + format_bytes(big_estimate - 1),
        std::string("its memory-share in --auth-tokens"), format_bytes(big_estimate)}) {
    EXPECT_NE(refused.error_message().find(part), std::string::npos)
        << part << ": " << refused.error_message();
  }
  EXPECT_TRUE(compute_modes(*stub, kAlice, alices.id()).ok());  // a smaller one fits her share
  big.set_session_id(bobs.id());
  auto bob_ctx = as(kBob);
  const grpc::Status admitted = testing::read_all(*stub->ComputeModes(bob_ctx.get(), big)).status;
  EXPECT_TRUE(admitted.ok()) << admitted.error_message();
  EXPECT_TRUE(testing::eventually([&] { return budget.reserved() == 0; }, 2s));
}

}  // namespace
}  // namespace modalfold::server
