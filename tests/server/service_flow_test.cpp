// The service end to end over loopback TCP with the generated stubs: the main flow, jobs,
// cancellation, deadlines, concurrency, health, the in-process channel, shutdown.

#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <thread>

#include "grpc/health/v1/health.grpc.pb.h"
#include "server/convert.h"
#include "server/embedded_server.h"
#include "server/ids.h"
#include "server/session_store.h"
#include "test_server.h"

namespace modalfold::server {
namespace {

using namespace std::chrono_literals;
using modalfold::testing::scaled;
using testing::context;
using testing::read_all;

class ServiceFlow : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = testing::TestServer::start();
    ASSERT_NE(server_, nullptr);
    stub_ = server_->stub();
  }
  std::unique_ptr<testing::TestServer> server_;
  std::unique_ptr<v1::ModalFold::Stub> stub_;
};

/// Both the server's overall health and the ModalFold service's report `expected`.
void expect_health(const std::shared_ptr<grpc::Channel>& channel,
                   grpc::health::v1::HealthCheckResponse::ServingStatus expected) {
  auto health = grpc::health::v1::Health::NewStub(channel);
  for (const char* service : {"", "modalfold.v1.ModalFold"}) {
    grpc::health::v1::HealthCheckRequest request;
    request.set_service(service);
    grpc::health::v1::HealthCheckResponse response;
    ASSERT_TRUE(health->Check(context().get(), request, &response).ok()) << service;
    EXPECT_EQ(response.status(), expected) << service;
  }
}

TEST_F(ServiceFlow, CreateModesModeExtrapolate) {
  const v1::Session session = testing::create_session(*stub_);
  EXPECT_EQ(session.summary().vertex_count(), 49);
  EXPECT_EQ(session.summary().dof_count(), 147);
  EXPECT_EQ(session.routing_key(), session.id());

  // Modes: phases, then the result.
  auto modes = testing::compute_modes(*stub_, session.id(), 20);
  ASSERT_TRUE(modes.status.ok()) << modes.status.error_message();
  ASSERT_FALSE(modes.events.empty());
  EXPECT_EQ(modes.events.front().phase(), "assemble");
  ASSERT_TRUE(modes.events.back().has_result());
  const v1::ModesResult& result = modes.events.back().result();
  EXPECT_EQ(result.eigenvalues_size(), 20);
  EXPECT_EQ(result.rigid_mode_count(), 6);
  EXPECT_EQ(result.mass(), v1::MASS_MODEL_LUMPED);
  EXPECT_FALSE(result.cached());
  for (int i = 1; i < 20; ++i) EXPECT_LE(result.eigenvalues(i - 1), result.eigenvalues(i));

  // Asking for fewer comes from the cache.
  auto again = testing::compute_modes(*stub_, session.id(), 10);
  ASSERT_TRUE(again.status.ok());
  ASSERT_EQ(again.events.size(), 1u);
  EXPECT_TRUE(again.events[0].result().cached());
  EXPECT_EQ(again.events[0].result().eigenvalues_size(), 10);
  EXPECT_EQ(again.events[0].result().eigenvalues(7), result.eigenvalues(7));

  v1::Session fetched;
  v1::GetSessionRequest get;
  get.set_session_id(session.id());
  ASSERT_TRUE(stub_->GetSession(context().get(), get, &fetched).ok());
  EXPECT_EQ(fetched.cached_modes().at("lumped"), 20);

  // GetMode in chunks of 50 values: offsets 0, 50, 100.
  v1::GetModeRequest mode;
  mode.set_session_id(session.id());
  mode.set_mode(6);
  mode.set_chunk_values(50);
  auto ctx = context();
  auto chunks = read_all(*stub_->GetMode(ctx.get(), mode));
  ASSERT_TRUE(chunks.status.ok()) << chunks.status.error_message();
  ASSERT_EQ(chunks.events.size(), 3u);
  EXPECT_EQ(chunks.events[2].offset(), 100);
  EXPECT_EQ(chunks.events[2].total(), 147);
  Eigen::VectorXd u(147);
  for (const auto& chunk : chunks.events) {
    u.segment(chunk.offset(), chunk.values().size() / 8) = unpack_chunk(chunk);
  }
  EXPECT_NEAR(u.norm(), 1.0, 1e-9);

  // Strain space: one value per hinge, in float.
  mode.set_space(v1::MODE_SPACE_STRAIN);
  mode.set_precision(v1::PRECISION_FLOAT);
  mode.set_chunk_values(0);
  auto ctx2 = context();
  auto strain = read_all(*stub_->GetMode(ctx2.get(), mode));
  ASSERT_TRUE(strain.status.ok()) << strain.status.error_message();
  ASSERT_EQ(strain.events.size(), 1u);
  EXPECT_EQ(strain.events[0].total(), session.summary().hinge_count());
  EXPECT_EQ(strain.events[0].precision(), v1::PRECISION_FLOAT);
  EXPECT_EQ(strain.events[0].values().size(), 4u * session.summary().hinge_count());

  // Extrapolation: 3 fixed steps, positions every 2nd step and on the last.
  v1::ExtrapolateRequest request = testing::extrapolate_request(session.id(), 6, 30, 3);
  request.set_positions_every(2);
  auto ctx3 = context();
  auto stream = read_all(*stub_->Extrapolate(ctx3.get(), request));
  ASSERT_TRUE(stream.status.ok()) << stream.status.error_message();
  std::vector<v1::Step> steps;
  int progress = 0;
  for (const auto& event : stream.events) {
    if (event.has_step()) steps.push_back(event.step());
    if (event.has_progress()) ++progress;
  }
  ASSERT_EQ(steps.size(), 3u);
  EXPECT_GT(progress, 0);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(steps[i].step(), i + 1);
    EXPECT_TRUE(steps[i].converged());
  }
  EXPECT_FALSE(steps[0].has_positions());
  EXPECT_EQ(steps[1].positions().total(), 147);
  EXPECT_EQ(steps[2].positions().total(), 147);  // the last always carries them
  EXPECT_LT(steps[0].coefficient(), steps[2].coefficient());
  EXPECT_NEAR(steps[2].max_fold_angle_deg(), 30, 15);
  ASSERT_TRUE(stream.events.back().has_summary());
  EXPECT_TRUE(stream.events.back().summary().completed());
  EXPECT_EQ(stream.events.back().summary().steps(), 3);
}

TEST_F(ServiceFlow, ExtrapolateComputesModesOnDemand) {
  const v1::Session session = testing::create_session(*stub_, testing::small_scene(4));
  auto ctx = context();
  auto stream = read_all(
      *stub_->Extrapolate(ctx.get(), testing::extrapolate_request(session.id(), 7, 20, 2)));
  ASSERT_TRUE(stream.status.ok()) << stream.status.error_message();
  v1::Session fetched;
  v1::GetSessionRequest get;
  get.set_session_id(session.id());
  ASSERT_TRUE(stub_->GetSession(context().get(), get, &fetched).ok());
  EXPECT_EQ(fetched.cached_modes().at("lumped"), 20);
}

TEST_F(ServiceFlow, DesignJobWatchedToTheEnd) {
  const v1::Session session = testing::create_session(*stub_, testing::small_scene(4));
  v1::StartDesignJobRequest start;
  start.set_session_id(session.id());
  start.mutable_spec()->add_modes(6);
  start.mutable_spec()->add_modes(7);
  v1::SphereTarget* sphere = start.mutable_spec()->mutable_objective()->mutable_sphere();
  for (int a = 0; a < 3; ++a) sphere->add_center(0);
  sphere->set_radius(0.09);
  start.mutable_spec()->set_max_iterations(5);
  v1::Job job;
  ASSERT_TRUE(stub_->StartDesignJob(context().get(), start, &job).ok());
  EXPECT_EQ(job.session_id(), session.id());
  EXPECT_FALSE(job.done());

  v1::WatchJobRequest watch;
  watch.set_job_id(job.id());
  auto ctx = context(60s);
  auto updates = read_all(*stub_->WatchJob(ctx.get(), watch));
  ASSERT_TRUE(updates.status.ok()) << updates.status.error_message();
  ASSERT_FALSE(updates.events.empty());
  const v1::Job& last = updates.events.back();
  EXPECT_TRUE(last.done());
  EXPECT_EQ(last.state(), v1::JOB_STATE_SUCCEEDED) << last.error();
  EXPECT_EQ(last.result().coefficients_size(), 2);
  EXPECT_FALSE(last.result().stop_reason().empty());
  EXPECT_EQ(last.result().positions().total(), session.summary().dof_count());
  EXPECT_GT(last.history_size(), 0);
  // (Intermediate states may be missed here: a small design can finish before the watch
  // starts. JobRunner.RunsToSuccessAndWatchSeesEveryChange covers them.)
  // A reconnecting watcher gets the final state at once.
  auto ctx2 = context();
  auto replay = read_all(*stub_->WatchJob(ctx2.get(), watch));
  ASSERT_TRUE(replay.status.ok());
  ASSERT_EQ(replay.events.size(), 1u);
  EXPECT_EQ(replay.events[0].state(), last.state());

  v1::GetJobRequest get;
  get.set_job_id(job.id());
  v1::Job fetched;
  ASSERT_TRUE(stub_->GetJob(context().get(), get, &fetched).ok());
  EXPECT_EQ(fetched.state(), last.state());
  v1::ListJobsRequest list;
  list.set_session_id(session.id());
  v1::ListJobsResponse jobs;
  ASSERT_TRUE(stub_->ListJobs(context().get(), list, &jobs).ok());
  ASSERT_EQ(jobs.jobs_size(), 1);
  v1::CancelJobRequest cancel;
  cancel.set_job_id(job.id());
  v1::Job after_cancel;
  ASSERT_TRUE(stub_->CancelJob(context().get(), cancel, &after_cancel).ok());
  EXPECT_EQ(after_cancel.state(), last.state());  // done jobs are left alone
}

/// An extrapolation that would run for many seconds.
v1::ExtrapolateRequest long_request(const std::string& session_id) {
  return testing::extrapolate_request(session_id, 6, 90, 5000);
}

TEST_F(ServiceFlow, ClientCancelStopsTheComputation) {
  const v1::Session session = testing::create_session(*stub_);
  ASSERT_TRUE(testing::compute_modes(*stub_, session.id(), 20).status.ok());
  grpc::ClientContext ctx;
  auto reader = stub_->Extrapolate(&ctx, long_request(session.id()));
  v1::ExtrapolateEvent event;
  bool got_step = false;
  while (reader->Read(&event)) {
    if (event.has_step()) {
      got_step = true;
      break;
    }
  }
  ASSERT_TRUE(got_step);
  const auto cancelled_at = std::chrono::steady_clock::now();
  ctx.TryCancel();
  while (reader->Read(&event)) {
  }
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::CANCELLED);
  // The worker notices within one Newton iteration (plus the 50 ms poll).
  EXPECT_TRUE(
      testing::eventually([&] { return server_->server().running_computations() == 0; }, 2s));
  EXPECT_LT(std::chrono::steady_clock::now() - cancelled_at, scaled(2s));
  // The session is free again: another computation runs at once.
  auto ctx2 = context(10s);
  EXPECT_TRUE(read_all(*stub_->Extrapolate(ctx2.get(), testing::extrapolate_request(session.id())))
                  .status.ok());
}

TEST_F(ServiceFlow, DeadlineExceededStopsTheComputation) {
  const v1::Session session = testing::create_session(*stub_);
  ASSERT_TRUE(testing::compute_modes(*stub_, session.id(), 20).status.ok());
  auto ctx = testing::expiring_context(300ms);
  auto result = read_all(*stub_->Extrapolate(ctx.get(), long_request(session.id())));
  EXPECT_EQ(result.status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  EXPECT_TRUE(
      testing::eventually([&] { return server_->server().running_computations() == 0; }, 2s));
}

TEST_F(ServiceFlow, EightConcurrentClients) {
  constexpr int kClients = 8;
  std::atomic<int> succeeded{0};
  std::vector<std::thread> clients;
  for (int c = 0; c < kClients; ++c) {
    clients.emplace_back([&, c] {
      // Each client its own channel, as separate processes would have.
      auto channel = grpc::CreateChannel(server_->target(), grpc::InsecureChannelCredentials());
      auto stub = v1::ModalFold::NewStub(channel);
      const v1::Session session = testing::create_session(*stub, testing::small_scene(4 + c % 3));
      if (session.id().empty()) return;
      auto modes = testing::compute_modes(*stub, session.id(), 12);
      if (!modes.status.ok()) {
        ADD_FAILURE() << "client " << c << " modes: " << modes.status.error_message();
        return;
      }
      auto ctx = context(60s);
      auto stream = read_all(
          *stub->Extrapolate(ctx.get(), testing::extrapolate_request(session.id(), 6 + c % 3)));
      if (!stream.status.ok() || !stream.events.back().has_summary()) {
        ADD_FAILURE() << "client " << c << " extrapolate: " << stream.status.error_message();
        return;
      }
      if (testing::get_mode_bytes(*stub, session.id(), 6).size() !=
          8u * session.summary().dof_count()) {
        ADD_FAILURE() << "client " << c << " GetMode size";
        return;
      }
      v1::DeleteSessionRequest del;
      del.set_session_id(session.id());
      v1::DeleteSessionResponse deleted;
      if (!stub->DeleteSession(context().get(), del, &deleted).ok()) return;
      succeeded.fetch_add(1);
    });
  }
  for (auto& client : clients) client.join();
  EXPECT_EQ(succeeded.load(), kClients);
  v1::ListSessionsResponse list;
  ASSERT_TRUE(stub_->ListSessions(context().get(), v1::ListSessionsRequest(), &list).ok());
  EXPECT_EQ(list.sessions_size(), 0);
}

TEST_F(ServiceFlow, ClientProposedSessionId) {
  const auto create = [&](const std::string* proposed, v1::Session* session) {
    auto ctx = context();
    if (proposed) ctx->AddMetadata(kSessionMetadataKey, *proposed);
    v1::CreateSessionRequest request;
    *request.mutable_scene() = testing::small_scene(2);
    return stub_->CreateSession(ctx.get(), request, session);
  };
  const std::string proposed = new_id();
  v1::Session session;
  ASSERT_TRUE(create(&proposed, &session).ok());
  EXPECT_EQ(session.id(), proposed);
  EXPECT_EQ(session.routing_key(), proposed);

  v1::Session again;
  const grpc::Status taken = create(&proposed, &again);
  EXPECT_EQ(taken.error_code(), grpc::StatusCode::ALREADY_EXISTS);
  EXPECT_NE(taken.error_message().find(proposed), std::string::npos) << taken.error_message();

  const std::string malformed[] = {"",
                                   "abc",
                                   std::string(32, 'A'),
                                   std::string(33, 'a'),
                                   std::string(31, '0') + "g",
                                   "../" + std::string(29, '0')};
  for (const std::string& bad : malformed) {
    v1::Session refused;
    const grpc::Status status = create(&bad, &refused);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << bad;
    EXPECT_NE(status.error_message().find(kSessionMetadataKey), std::string::npos)
        << status.error_message();
  }

  v1::Session chosen_by_server;
  ASSERT_TRUE(create(nullptr, &chosen_by_server).ok());
  EXPECT_TRUE(is_valid_id(chosen_by_server.id())) << chosen_by_server.id();
  EXPECT_NE(chosen_by_server.id(), proposed);
}

TEST_F(ServiceFlow, HealthIsServing) {
  expect_health(server_->channel(), grpc::health::v1::HealthCheckResponse::SERVING);
}

TEST_F(ServiceFlow, SessionsListAndDelete) {
  const v1::Session a = testing::create_session(*stub_, testing::small_scene(2));
  const v1::Session b = testing::create_session(*stub_, testing::small_scene(2));
  v1::ListSessionsRequest list;
  list.set_page_size(1);
  v1::ListSessionsResponse page;
  ASSERT_TRUE(stub_->ListSessions(context().get(), list, &page).ok());
  EXPECT_EQ(page.sessions_size(), 1);
  EXPECT_FALSE(page.next_page_token().empty());
  v1::DeleteSessionRequest del;
  del.set_session_id(a.id());
  v1::DeleteSessionResponse deleted;
  ASSERT_TRUE(stub_->DeleteSession(context().get(), del, &deleted).ok());
  EXPECT_EQ(stub_->DeleteSession(context().get(), del, &deleted).error_code(),
            grpc::StatusCode::NOT_FOUND);
  v1::GetSessionRequest get;
  get.set_session_id(a.id());
  v1::Session fetched;
  EXPECT_EQ(stub_->GetSession(context().get(), get, &fetched).error_code(),
            grpc::StatusCode::NOT_FOUND);
  get.set_session_id(b.id());
  EXPECT_TRUE(stub_->GetSession(context().get(), get, &fetched).ok());
}

TEST_F(ServiceFlow, ShutdownDrainsThenCancelsALongStream) {
  // The stream must outlast the drain's grace on any machine: on the default 6x6 sheet the
  // 5000 steps of long_request() can end within the 2 s grace once step writes no longer
  // hold the worker (coalesced progress), and did under ctest -j2. A 16x16 sheet's steps
  // take several times as long, and a Newton iteration stays short enough for the cancel.
  constexpr int kLongStreamCells = 16;
  const v1::Session session =
      testing::create_session(*stub_, testing::small_scene(kLongStreamCells));
  ASSERT_TRUE(testing::compute_modes(*stub_, session.id(), 20).status.ok());
  grpc::ClientContext ctx;
  auto reader = stub_->Extrapolate(&ctx, long_request(session.id()));
  v1::ExtrapolateEvent event;
  ASSERT_TRUE(reader->Read(&event));
  const auto grace = testing::test_options().service.shutdown_grace;
  const auto start = std::chrono::steady_clock::now();
  server_->server().shutdown();
  const auto took = std::chrono::steady_clock::now() - start;
  EXPECT_GE(took, grace);               // drained for the whole grace: the stream was still running
  EXPECT_LT(took, grace + scaled(2s));  // then cancelled within about one Newton iteration
  while (reader->Read(&event)) {
  }
  const grpc::Status status = reader->Finish();
  EXPECT_FALSE(status.ok());
  EXPECT_EQ(server_->server().running_computations(), 0);
}

TEST_F(ServiceFlow, DrainReportsNotServingWhileCallsInFlightFinish) {
  const v1::Session session = testing::create_session(*stub_);
  ASSERT_TRUE(testing::compute_modes(*stub_, session.id(), 20).status.ok());
  auto state = server_->server().sessions().get(session.id());
  ASSERT_TRUE(state.ok());
  // The modes task lets go of its registration just after its stream ends; until it has,
  // "one computation running" below could be that task and not the extrapolation.
  ASSERT_TRUE(
      testing::eventually([&] { return server_->server().running_computations() == 0; }, 5s));
  // Holding the session's computation lease keeps the extrapolation below in flight (waiting
  // for the session on its RPC thread) until we let it go, whatever the machine's speed.
  std::unique_lock hold((*state)->computation_mutex());
  grpc::ClientContext ctx;
  auto reader = stub_->Extrapolate(&ctx, testing::extrapolate_request(session.id()));
  ASSERT_TRUE(testing::eventually([&] { return server_->server().calls_in_flight() == 1; }, 5s));

  server_->server().begin_drain();
  expect_health(server_->channel(), grpc::health::v1::HealthCheckResponse::NOT_SERVING);
  v1::GetSessionRequest get;
  get.set_session_id(session.id());
  v1::Session fetched;
  EXPECT_EQ(stub_->GetSession(context().get(), get, &fetched).error_code(),
            grpc::StatusCode::UNAVAILABLE);  // new calls are refused
  EXPECT_EQ(server_->server().calls_in_flight(), 1);

  hold.unlock();
  const auto result = read_all(*reader);
  ASSERT_TRUE(result.status.ok()) << result.status.error_message();  // finished, not cancelled
  ASSERT_FALSE(result.events.empty());
  ASSERT_TRUE(result.events.back().has_summary());
  EXPECT_TRUE(result.events.back().summary().completed());

  const auto start = std::chrono::steady_clock::now();
  server_->server().shutdown();
  EXPECT_LT(std::chrono::steady_clock::now() - start,
            testing::test_options().service.shutdown_grace);
}

TEST(EmbeddedServer, InProcessChannel) {
  testing::test_options();  // quiet logs
  EmbeddedServerOptions options = EmbeddedServer::default_options();
  options.workers = 1;
  auto embedded = EmbeddedServer::start(options);
  ASSERT_TRUE(embedded.ok()) << embedded.status().to_string();
  auto stub = v1::ModalFold::NewStub((*embedded)->channel());
  v1::Scene scene;
  scene.mutable_mesh()->set_path(std::string(MODALFOLD_EXAMPLES_DIR) + "/meshes/square20x20.obj");
  const v1::Session session = testing::create_session(*stub, scene);  // paths allowed here
  EXPECT_EQ(session.summary().vertex_count(), 441);
  auto modes = testing::compute_modes(*stub, session.id(), 8);
  ASSERT_TRUE(modes.status.ok()) << modes.status.error_message();
  EXPECT_EQ(modes.events.back().result().eigenvalues_size(), 8);
  (*embedded)->shutdown();
}

}  // namespace
}  // namespace modalfold::server
