// The client library against the embedded in-process server and a modalfoldd child process:
// every typed call, chunk reassembly, cancellation, status mapping, bearer tokens, and that
// remote and embedded give the same numbers.
#include "client/client.h"

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <mutex>
#include <numeric>

#include "client/core_convert.h"
#include "client/embedded_client.h"
#include "client/mesh_upload.h"
#include "client/rpc_status.h"
#include "client/session_metadata.h"
#include "client/wire_convert.h"
#include "client_test_support.h"
#include "core/modes/linear_modes.h"
#include "modalfold/v1/service.grpc.pb.h"
#include "scene/scene_json.h"
#include "server/convert.h"
#include "server/ids.h"

namespace modalfold {
namespace {

using client_test::Daemon;
using client_test::TempDir;

v1::Scene small_scene() {
  StatusOr<v1::Scene> scene = scene::parse_scene_json(client_test::kSmallSceneJson);
  EXPECT_TRUE(scene.ok()) << scene.status().to_string();
  return *scene;
}

v1::ExtrapolateRequest fold_request(const std::string& session_id, int mode, int steps) {
  v1::ExtrapolateRequest request;
  request.set_session_id(session_id);
  v1::ModeWeight* weight = request.add_modes();
  weight->set_mode(mode);
  weight->set_weight(1.0);
  request.mutable_schedule()->set_max_linearised_fold_angle_deg(30.0);
  request.mutable_schedule()->set_steps(steps);
  request.set_positions_every(1);
  return request;
}

/// A client of the daemon at its address, without TLS or a token.
StatusOr<Client> connect_plain(const Daemon& daemon) {
  RemoteOptions options;
  options.address = daemon.address();
  return Client::connect_remote(options);
}

Client embedded_client() {
  StatusOr<Client> client = start_embedded_client();
  EXPECT_TRUE(client.ok()) << client.status().to_string();
  return std::move(*client);
}

TEST(SessionMetadata, KeyIsTheContractString) {
  EXPECT_STREQ(kSessionMetadataKey, "x-modalfold-session");
}

TEST(RpcStatus, MapsCodesAndKeepsTheServerText) {
  const Status invalid = from_grpc_status(
      grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "mesh.rectangle.nx: bad"), "x");
  EXPECT_EQ(invalid.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(invalid.message(), "mesh.rectangle.nx: bad");
  EXPECT_EQ(from_grpc_status(grpc::Status(grpc::StatusCode::NOT_FOUND, "s"), "x").code(),
            StatusCode::kNotFound);
  EXPECT_EQ(
      from_grpc_status(grpc::Status(grpc::StatusCode::ABORTED, "numerical failure: n"), "x").code(),
      StatusCode::kNumericalFailure);
  const Status down =
      from_grpc_status(grpc::Status(grpc::StatusCode::UNAVAILABLE, "refused"), "h:1");
  EXPECT_EQ(down.code(), StatusCode::kUnavailable);
  EXPECT_TRUE(is_unavailable(down));
  EXPECT_NE(down.message().find("h:1"), std::string::npos);
  EXPECT_NE(down.message().find("refused"), std::string::npos);
  // The code decides, not the wording.
  EXPECT_FALSE(is_unavailable(internal_error("server unavailable at h:1")));
  const Status refused =
      from_grpc_status(grpc::Status(grpc::StatusCode::UNAUTHENTICATED, "bad token"), "h:1");
  EXPECT_EQ(refused.code(), StatusCode::kUnauthenticated);
  EXPECT_NE(refused.message().find("bad token"), std::string::npos);
  EXPECT_EQ(from_grpc_status(grpc::Status(grpc::StatusCode::ALREADY_EXISTS, "taken"), "x").code(),
            StatusCode::kAlreadyExists);
  EXPECT_TRUE(from_grpc_status(grpc::Status::OK, "x").ok());
}

// The client's conversions invert the server's (server/convert.h), field by field.
TEST(WireConvert, StepRoundTrip) {
  StepRecord record;
  record.step = 3;
  record.coefficient = 0.25;
  record.energy = {1.5e-3, 2.5e-2, 1e-6};
  record.max_in_plane_strain = 4.68e-2;
  record.displacement_norm = 0.031;
  record.max_fold_angle_deg = 47.5;
  record.newton_iterations = 11;
  record.residual = 3e-9;
  record.gradient_norm = 2e-7;
  record.converged = true;
  record.stable = false;
  record.escaped_saddle = true;
  record.contact_active = true;
  record.min_distance = 1e-3;
  record.seconds = 0.75;
  record.contact_seconds = 0.125;
  record.positions = Eigen::VectorXd::LinSpaced(9, -0.1, 0.1 / 3.0);

  StatusOr<StepRecord> back = to_step_record(server::to_step(record, true, v1::PRECISION_DOUBLE));
  ASSERT_TRUE(back.ok()) << back.status().to_string();
  EXPECT_EQ(back->step, record.step);
  EXPECT_EQ(back->coefficient, record.coefficient);
  EXPECT_EQ(back->energy.membrane, record.energy.membrane);
  EXPECT_EQ(back->energy.bending, record.energy.bending);
  EXPECT_EQ(back->energy.contact, record.energy.contact);
  EXPECT_EQ(back->max_in_plane_strain, record.max_in_plane_strain);
  EXPECT_EQ(back->displacement_norm, record.displacement_norm);
  EXPECT_EQ(back->max_fold_angle_deg, record.max_fold_angle_deg);
  EXPECT_EQ(back->newton_iterations, record.newton_iterations);
  EXPECT_EQ(back->residual, record.residual);
  EXPECT_EQ(back->gradient_norm, record.gradient_norm);
  EXPECT_EQ(back->converged, record.converged);
  EXPECT_EQ(back->stable, record.stable);
  EXPECT_EQ(back->escaped_saddle, record.escaped_saddle);
  EXPECT_EQ(back->contact_active, record.contact_active);
  EXPECT_EQ(back->min_distance, record.min_distance);
  EXPECT_EQ(back->seconds, record.seconds);
  EXPECT_EQ(back->contact_seconds, record.contact_seconds);
  EXPECT_EQ(back->positions, record.positions);  // float64 on the wire: bit for bit

  EXPECT_FALSE(back->lattice_vectors.has_value());  // not periodic
  record.lattice_vectors =
      LatticeVectors{Eigen::Vector3d(0.097, 0.0, 0.003), Eigen::Vector3d(0.001, 0.099, 0.0)};
  StatusOr<StepRecord> periodic =
      to_step_record(server::to_step(record, false, v1::PRECISION_DOUBLE));
  ASSERT_TRUE(periodic.ok()) << periodic.status().to_string();
  ASSERT_TRUE(periodic->lattice_vectors.has_value());
  EXPECT_EQ((*periodic->lattice_vectors)[0], (*record.lattice_vectors)[0]);
  EXPECT_EQ((*periodic->lattice_vectors)[1], (*record.lattice_vectors)[1]);
  v1::Step short_lattice = server::to_step(record, false, v1::PRECISION_DOUBLE);
  short_lattice.mutable_lattice_vector_1()->RemoveLast();
  const Status bad_lattice = to_step_record(short_lattice).status();
  EXPECT_EQ(bad_lattice.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad_lattice.message().find("step.lattice_vector_1"), std::string::npos)
      << bad_lattice.message();
  record.lattice_vectors.reset();

  StatusOr<StepRecord> single = to_step_record(server::to_step(record, true, v1::PRECISION_FLOAT));
  ASSERT_TRUE(single.ok());
  EXPECT_TRUE(single->positions.isApprox(record.positions, 1e-6));
  StatusOr<StepRecord> bare = to_step_record(server::to_step(record, false, v1::PRECISION_DOUBLE));
  ASSERT_TRUE(bare.ok());
  EXPECT_EQ(bare->positions.size(), 0);

  v1::Step broken = server::to_step(record, true, v1::PRECISION_DOUBLE);
  broken.mutable_positions()->mutable_values()->pop_back();
  EXPECT_EQ(to_step_record(broken).status().code(), StatusCode::kInternal);
}

TEST(WireConvert, ModesResultAndSummaryRoundTrip) {
  LinearModes modes;
  modes.mass = MassModel::kNone;
  modes.eigenvalues = Eigen::Vector4d(0.0, 1.0, 1.0, 2.0);
  modes.residuals = Eigen::Vector4d(1e-12, 2e-12, 3e-12, 4e-12);
  modes.rigid_mode_count = 1;
  modes.degenerate_groups = {{1, 2}};
  modes.shift = -0.5;
  const ModesResult result = to_modes_result(server::to_modes_result(modes, 4, true, 0.125));
  EXPECT_EQ(result.mass, v1::MASS_MODEL_NONE);
  EXPECT_EQ(result.eigenvalues, (std::vector<double>{0.0, 1.0, 1.0, 2.0}));
  EXPECT_EQ(result.residuals, (std::vector<double>{1e-12, 2e-12, 3e-12, 4e-12}));
  EXPECT_EQ(result.rigid_mode_count, 1);
  EXPECT_EQ(result.degenerate_groups, (std::vector<std::vector<int>>{{1, 2}}));
  EXPECT_EQ(result.shift, -0.5);
  EXPECT_EQ(result.seconds, 0.125);
  EXPECT_TRUE(result.cached);

  ExtrapolationResult extrapolation;
  extrapolation.steps.resize(2);
  extrapolation.total_newton_iterations = 17;
  extrapolation.completed = false;
  extrapolation.failure = numerical_failure("step 3: Newton stalled");
  extrapolation.coefficient_per_degree = 0.0125;
  const ExtrapolationSummary summary =
      to_extrapolation_summary(server::to_summary(extrapolation, 2.5));
  EXPECT_EQ(summary.steps, 2);
  EXPECT_EQ(summary.total_newton_iterations, 17);
  EXPECT_FALSE(summary.completed);
  EXPECT_NE(summary.failure.find("step 3: Newton stalled"), std::string::npos);
  EXPECT_EQ(summary.seconds, 2.5);
  EXPECT_EQ(summary.coefficient_per_degree, 0.0125);
}

TEST(ChannelClient, NeedsAChannel) {
  StatusOr<Client> client = Client::over_channel(ChannelOptions{});
  ASSERT_FALSE(client.ok());
  EXPECT_EQ(client.status().code(), StatusCode::kInvalidArgument);
}

TEST(EmbeddedClient, SessionModesExtrapolation) {
  Client client = embedded_client();
  EXPECT_TRUE(client.is_embedded());
  EXPECT_EQ(client.target(), "embedded");

  StatusOr<v1::Session> session = client.create_session(small_scene());
  ASSERT_TRUE(session.ok()) << session.status().to_string();
  EXPECT_EQ(session->summary().vertex_count(), client_test::kSmallVertexCount);
  const std::string id = session->id();

  std::vector<std::string> phases;
  StatusOr<ModesResult> modes =
      client.compute_modes(id, 12, v1::MASS_MODEL_LUMPED, {}, [&](const ModesProgress& progress) {
        phases.push_back(progress.phase);
        return true;
      });
  ASSERT_TRUE(modes.ok()) << modes.status().to_string();
  ASSERT_EQ(modes->eigenvalues.size(), 12u);
  EXPECT_EQ(modes->rigid_mode_count, 6);  // a free sheet
  EXPECT_TRUE(std::is_sorted(modes->eigenvalues.begin(), modes->eigenvalues.end()));
  ASSERT_EQ(modes->residuals.size(), 12u);
  for (std::size_t i = 6; i < modes->residuals.size(); ++i) EXPECT_LT(modes->residuals[i], 1e-6);
  EXPECT_GT(modes->eigenvalues[6], 0.0);
  EXPECT_FALSE(phases.empty());

  // A second request is served from the session's cache, with the same numbers.
  StatusOr<ModesResult> again = client.compute_modes(id, 12, v1::MASS_MODEL_LUMPED);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->eigenvalues, modes->eigenvalues);

  StatusOr<std::vector<double>> mode = client.get_mode(id, 6);
  ASSERT_TRUE(mode.ok()) << mode.status().to_string();
  ASSERT_EQ(mode->size(), 3u * client_test::kSmallVertexCount);
  const double norm = std::sqrt(std::inner_product(mode->begin(), mode->end(), mode->begin(), 0.0));
  EXPECT_NEAR(norm, 1.0, 1e-9);
  StatusOr<std::vector<double>> strain = client.get_mode(id, 6, v1::MODE_SPACE_STRAIN);
  ASSERT_TRUE(strain.ok()) << strain.status().to_string();
  EXPECT_EQ(static_cast<int>(strain->size()), session->summary().hinge_count());

  std::vector<StepRecord> steps;
  int newton_updates = 0;
  StatusOr<ExtrapolationSummary> summary = client.extrapolate(
      fold_request(id, 6, 3),
      [&](const v1::Step& wire) {
        StatusOr<StepRecord> step = to_step_record(wire);
        EXPECT_TRUE(step.ok()) << step.status().to_string();
        if (step.ok()) steps.push_back(std::move(*step));
        return true;
      },
      [&](const ExtrapolationProgress&) {
        ++newton_updates;
        return true;
      });
  ASSERT_TRUE(summary.ok()) << summary.status().to_string();
  EXPECT_TRUE(summary->completed) << summary->failure;
  ASSERT_EQ(steps.size(), 3u);
  for (std::size_t k = 0; k < steps.size(); ++k) {
    EXPECT_EQ(steps[k].step, static_cast<int>(k) + 1);
    EXPECT_EQ(steps[k].positions.size(), 3 * client_test::kSmallVertexCount);
    EXPECT_TRUE(steps[k].converged);
    EXPECT_GT(steps[k].energy.bending, 0.0);
  }
  EXPECT_LT(steps[0].coefficient, steps[2].coefficient);
  EXPECT_NEAR(steps[2].max_fold_angle_deg, 30.0, 15.0);
  EXPECT_GT(newton_updates, 0);
}

TEST(EmbeddedClient, CallbackReturningFalseCancels) {
  Client client = embedded_client();
  StatusOr<v1::Session> session = client.create_session(small_scene());
  ASSERT_TRUE(session.ok());
  int seen = 0;
  StatusOr<ExtrapolationSummary> summary =
      client.extrapolate(fold_request(session->id(), 6, 5), [&](const v1::Step&) {
        ++seen;
        return false;
      });
  ASSERT_FALSE(summary.ok());
  EXPECT_EQ(summary.status().code(), StatusCode::kCancelled);
  EXPECT_EQ(seen, 1);
  // The session is still usable afterwards.
  EXPECT_TRUE(client.extrapolate(fold_request(session->id(), 6, 2)).ok());
}

TEST(EmbeddedClient, SessionsListShowDelete) {
  Client client = embedded_client();
  StatusOr<v1::Session> first = client.create_session(small_scene());
  StatusOr<v1::Session> second = client.create_session(small_scene());
  ASSERT_TRUE(first.ok() && second.ok());
  StatusOr<std::vector<v1::Session>> all = client.list_sessions();
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->size(), 2u);
  StatusOr<v1::Session> got = client.get_session(first->id());
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(got->scene().name(), "small");
  ASSERT_TRUE(client.delete_session(first->id()).ok());
  StatusOr<v1::Session> gone = client.get_session(first->id());
  ASSERT_FALSE(gone.ok());
  EXPECT_EQ(gone.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(client.list_sessions()->size(), 1u);
}

TEST(EmbeddedClient, ErrorsKeepTheServersFieldPath) {
  Client client = embedded_client();
  v1::Scene scene = small_scene();
  scene.mutable_material()->mutable_isotropic()->set_thickness(-1.0);
  StatusOr<v1::Session> session = client.create_session(scene);
  ASSERT_FALSE(session.ok());
  EXPECT_EQ(session.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(session.status().message().find("thickness"), std::string::npos)
      << session.status().message();
  StatusOr<v1::Job> job = client.get_job("no-such-job");
  ASSERT_FALSE(job.ok());
  EXPECT_NE(job.status().code(), StatusCode::kOk);
}

TEST(EmbeddedClient, HealthIsServing) {
  Client client = embedded_client();
  StatusOr<HealthStatus> health = client.health();
  ASSERT_TRUE(health.ok()) << health.status().to_string();
  EXPECT_EQ(*health, HealthStatus::kServing);
  StatusOr<HealthStatus> service = client.health("modalfold.v1.ModalFold");
  ASSERT_TRUE(service.ok());
  EXPECT_EQ(*service, HealthStatus::kServing);
}

TEST(EmbeddedClient, DesignJobRunsToTheEndAndWatchSeesEveryState) {
  Client client = embedded_client();
  StatusOr<v1::Session> session = client.create_session(small_scene());
  ASSERT_TRUE(session.ok());
  v1::DesignSpec spec;
  spec.add_modes(6);
  spec.add_modes(7);
  v1::SphereTarget* sphere = spec.mutable_objective()->mutable_sphere();
  for (int i = 0; i < 3; ++i) sphere->add_center(0.0);
  sphere->set_radius(0.09);
  spec.set_max_iterations(4);
  StatusOr<v1::Job> job = client.start_design_job(session->id(), spec);
  ASSERT_TRUE(job.ok()) << job.status().to_string();
  int updates = 0;
  StatusOr<v1::Job> done = client.watch_job(job->id(), [&](const v1::Job&) {
    ++updates;
    return true;
  });
  ASSERT_TRUE(done.ok()) << done.status().to_string();
  EXPECT_TRUE(done->done());
  EXPECT_GE(updates, 1);
  EXPECT_NE(done->state(), v1::JOB_STATE_RUNNING);
  if (done->state() == v1::JOB_STATE_SUCCEEDED) {
    EXPECT_EQ(done->result().coefficients_size(), 2);
    EXPECT_FALSE(done->history().empty());
  }
  StatusOr<std::vector<v1::Job>> jobs = client.list_jobs(session->id());
  ASSERT_TRUE(jobs.ok());
  ASSERT_EQ(jobs->size(), 1u);
  // Cancelling a finished job is harmless and returns it.
  StatusOr<v1::Job> cancelled = client.cancel_job(job->id());
  ASSERT_TRUE(cancelled.ok()) << cancelled.status().to_string();
  EXPECT_TRUE(cancelled->done());
}

/// A scripted ModalFold service that records what each call carried: metadata and deadline.
class RecordingService final : public v1::ModalFold::Service {
 public:
  struct Call {
    std::string method;
    std::string authorization;
    std::string session_key;
    double deadline_seconds = 0.0;  ///< time left when the call arrived
  };

  std::vector<Call> calls() {
    std::lock_guard lock(mutex_);
    return calls_;
  }
  int unavailable_get_sessions = 2;     ///< GetSession fails this many times first
  int unavailable_create_sessions = 0;  ///< CreateSession fails this many times first
  static constexpr int kModeValues = 10;

  grpc::Status CreateSession(grpc::ServerContext* context, const v1::CreateSessionRequest*,
                             v1::Session* session) override {
    if (record("CreateSession", context, unavailable_create_sessions)) return unavailable();
    session->set_id("s1");
    session->set_routing_key("route-7");
    return grpc::Status::OK;
  }
  grpc::Status GetSession(grpc::ServerContext* context, const v1::GetSessionRequest* request,
                          v1::Session* session) override {
    if (record("GetSession", context, unavailable_get_sessions)) return unavailable();
    session->set_id(request->session_id());
    return grpc::Status::OK;
  }
  grpc::Status ComputeModes(grpc::ServerContext* context, const v1::ComputeModesRequest* request,
                            grpc::ServerWriter<v1::ComputeModesEvent>* writer) override {
    int never = 0;
    record("ComputeModes", context, never);
    v1::ComputeModesEvent phase;
    phase.set_phase("eigensolve");
    phase.set_iterations(3);
    writer->Write(phase);
    v1::ComputeModesEvent result;
    for (int i = 0; i < request->count(); ++i) result.mutable_result()->add_eigenvalues(i);
    result.mutable_result()->set_rigid_mode_count(1);
    result.mutable_result()->add_degenerate_group_sizes(2);
    result.mutable_result()->add_degenerate_group_members(1);
    result.mutable_result()->add_degenerate_group_members(2);
    writer->Write(result);
    return grpc::Status::OK;
  }
  /// kModeValues values 0.5 * i in chunks of 4, the last one sent first (order must not matter).
  grpc::Status GetMode(grpc::ServerContext* context, const v1::GetModeRequest*,
                       grpc::ServerWriter<v1::ArrayChunk>* writer) override {
    int never = 0;
    record("GetMode", context, never);
    for (int offset : {8, 0, 4}) {
      v1::ArrayChunk chunk;
      chunk.set_offset(offset);
      chunk.set_total(kModeValues);
      chunk.set_precision(v1::PRECISION_DOUBLE);
      std::string bytes;
      for (int i = offset; i < std::min(offset + 4, kModeValues); ++i) {
        const double value = 0.5 * i;
        bytes.append(reinterpret_cast<const char*>(&value), sizeof value);
      }
      chunk.set_values(bytes);
      writer->Write(chunk);
    }
    return grpc::Status::OK;
  }
  grpc::Status StartDesignJob(grpc::ServerContext* context,
                              const v1::StartDesignJobRequest* request, v1::Job* job) override {
    int never = 0;
    record("StartDesignJob", context, never);
    job->set_id("j1");
    job->set_session_id(request->session_id());
    job->set_state(v1::JOB_STATE_QUEUED);
    return grpc::Status::OK;
  }
  grpc::Status GetJob(grpc::ServerContext* context, const v1::GetJobRequest* request,
                      v1::Job* job) override {
    int never = 0;
    record("GetJob", context, never);
    job->set_id(request->job_id());
    job->set_state(v1::JOB_STATE_RUNNING);
    return grpc::Status::OK;
  }
  /// First connection: the running job, then the connection "drops". Second: running, done.
  grpc::Status WatchJob(grpc::ServerContext* context, const v1::WatchJobRequest* request,
                        grpc::ServerWriter<v1::Job>* writer) override {
    int never = 0;
    record("WatchJob", context, never);
    v1::Job job;
    job.set_id(request->job_id());
    job.set_state(v1::JOB_STATE_RUNNING);
    job.add_history()->set_iteration(0);
    writer->Write(job);
    if (watch_connections_++ == 0) return unavailable();
    job.add_history()->set_iteration(1);
    job.set_state(v1::JOB_STATE_SUCCEEDED);
    job.set_done(true);
    writer->Write(job);
    return grpc::Status::OK;
  }

 private:
  static grpc::Status unavailable() {
    return grpc::Status(grpc::StatusCode::UNAVAILABLE, "scripted outage");
  }
  /// Records the call; true when it should fail (and counts the failure down).
  bool record(const std::string& method, grpc::ServerContext* context, int& failures) {
    Call call;
    call.method = method;
    const auto& metadata = context->client_metadata();
    if (auto found = metadata.find("authorization"); found != metadata.end()) {
      call.authorization.assign(found->second.data(), found->second.size());
    }
    if (auto found = metadata.find(kSessionMetadataKey); found != metadata.end()) {
      call.session_key.assign(found->second.data(), found->second.size());
    }
    call.deadline_seconds =
        std::chrono::duration<double>(context->deadline() - std::chrono::system_clock::now())
            .count();
    std::lock_guard lock(mutex_);
    calls_.push_back(call);
    if (failures > 0) {
      --failures;
      return true;
    }
    return false;
  }

  std::mutex mutex_;
  std::vector<Call> calls_;
  int watch_connections_ = 0;
};

class ScriptedServer : public ::testing::Test {
 protected:
  void SetUp() override {
    grpc::ServerBuilder builder;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port_);
    builder.RegisterService(&service_);
    server_ = builder.BuildAndStart();
    ASSERT_TRUE(server_ && port_ > 0);
    client_test::write_file(dir_ / "token", "  tok-123\n");
    client_ = new_client();
    ASSERT_TRUE(client_);
  }
  /// Another client of the scripted server, as a separate process would have: it shares
  /// nothing with client_ (no learnt routing keys).
  std::unique_ptr<Client> new_client() {
    RemoteOptions options;
    options.address = "127.0.0.1:" + std::to_string(port_);
    options.token_file = (dir_ / "token").string();
    options.retry.initial_backoff = std::chrono::milliseconds(5);
    StatusOr<Client> client = Client::connect_remote(options);
    EXPECT_TRUE(client.ok()) << client.status().to_string();
    return client.ok() ? std::make_unique<Client>(std::move(*client)) : nullptr;
  }
  void TearDown() override {
    client_.reset();
    if (server_) server_->Shutdown();
  }
  std::vector<RecordingService::Call> calls_of(const std::string& method) {
    std::vector<RecordingService::Call> found;
    for (const auto& call : service_.calls()) {
      if (call.method == method) found.push_back(call);
    }
    return found;
  }

  TempDir dir_;
  RecordingService service_;
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;
  std::unique_ptr<Client> client_;
};

TEST_F(ScriptedServer, TokenRoutingKeyAndDeadlinesOnEveryCall) {
  ASSERT_TRUE(client_->create_session(small_scene()).ok());
  ASSERT_TRUE(client_->get_session("s1").ok());
  ASSERT_TRUE(client_->compute_modes("s1", 4, v1::MASS_MODEL_LUMPED).ok());
  for (const auto& call : service_.calls()) {
    EXPECT_EQ(call.authorization, "Bearer tok-123") << call.method;
    if (call.method == "CreateSession") {
      EXPECT_TRUE(server::is_valid_id(call.session_key)) << call.session_key;  // proposed id
    } else {
      EXPECT_EQ(call.session_key, "route-7") << call.method;  // learnt from CreateSession
    }
    const double expected = call.method == "ComputeModes" ? 600.0 : 30.0;
    EXPECT_GT(call.deadline_seconds, expected - 5.0) << call.method;
    EXPECT_LE(call.deadline_seconds, expected + 1.0) << call.method;
  }
}

TEST_F(ScriptedServer, RoutingKeyOfCreateSessionIsFreshPerClientAndSession) {
  std::unique_ptr<Client> other = new_client();
  ASSERT_TRUE(other);
  ASSERT_TRUE(client_->create_session(small_scene()).ok());
  ASSERT_TRUE(other->create_session(small_scene()).ok());
  ASSERT_TRUE(client_->create_session(small_scene()).ok());
  const auto creations = calls_of("CreateSession");
  ASSERT_EQ(creations.size(), 3u);
  for (const auto& call : creations) {
    EXPECT_TRUE(server::is_valid_id(call.session_key)) << call.session_key;
  }
  EXPECT_NE(creations[0].session_key, creations[1].session_key);  // two clients
  EXPECT_NE(creations[0].session_key, creations[2].session_key);  // two sessions of one client
}

TEST_F(ScriptedServer, FreshClientRoutesJobsAndSessionsByTheirIds) {
  // As `modalfold jobs watch JOB --server ...` in a new process: only the ids are known.
  const std::string session_id = server::new_id();
  const std::string job_id = server::new_job_id(session_id);
  std::unique_ptr<Client> fresh = new_client();
  ASSERT_TRUE(fresh);
  StatusOr<v1::Job> watched = fresh->watch_job(job_id);
  ASSERT_TRUE(watched.ok()) << watched.status().to_string();
  ASSERT_TRUE(fresh->get_job(job_id).ok());
  ASSERT_TRUE(fresh->get_session(session_id).ok());
  for (const char* method : {"WatchJob", "GetJob", "GetSession"}) {
    const auto calls = calls_of(method);
    ASSERT_FALSE(calls.empty()) << method;
    for (const auto& call : calls) EXPECT_EQ(call.session_key, session_id) << method;
  }
  // An id that names no session (not "<session id>-<hex>") routes nowhere in particular.
  ASSERT_TRUE(new_client()->get_job("j-unknown").ok());
  EXPECT_EQ(calls_of("GetJob").back().session_key, "");
}

TEST_F(ScriptedServer, IdempotentCallsAreRetriedOnUnavailable) {
  StatusOr<v1::Session> session = client_->get_session("s1");
  ASSERT_TRUE(session.ok()) << session.status().to_string();
  EXPECT_EQ(calls_of("GetSession").size(), 3u);  // two outages, then success

  service_.unavailable_create_sessions = 1;
  StatusOr<v1::Session> created = client_->create_session(small_scene());
  ASSERT_FALSE(created.ok());
  EXPECT_TRUE(is_unavailable(created.status()));
  EXPECT_EQ(calls_of("CreateSession").size(), 1u);  // not idempotent: never repeated
}

TEST_F(ScriptedServer, StreamsAreReassembled) {
  std::vector<ModesProgress> progress;
  StatusOr<ModesResult> modes =
      client_->compute_modes("s1", 5, v1::MASS_MODEL_NONE, {}, [&](const ModesProgress& p) {
        progress.push_back(p);
        return true;
      });
  ASSERT_TRUE(modes.ok());
  EXPECT_EQ(modes->eigenvalues, (std::vector<double>{0, 1, 2, 3, 4}));
  EXPECT_EQ(modes->degenerate_groups, (std::vector<std::vector<int>>{{1, 2}}));
  ASSERT_EQ(progress.size(), 1u);
  EXPECT_EQ(progress[0].phase, "eigensolve");
  EXPECT_EQ(progress[0].iterations, 3);

  StatusOr<std::vector<double>> mode = client_->get_mode("s1", 0);
  ASSERT_TRUE(mode.ok()) << mode.status().to_string();
  ASSERT_EQ(mode->size(), static_cast<std::size_t>(RecordingService::kModeValues));
  for (int i = 0; i < RecordingService::kModeValues; ++i) EXPECT_EQ((*mode)[i], 0.5 * i);
}

TEST_F(ScriptedServer, WatchJobReconnectsAndResumes) {
  ASSERT_TRUE(client_->create_session(small_scene()).ok());
  ASSERT_TRUE(client_->start_design_job("s1", v1::DesignSpec()).ok());
  std::vector<int> history_sizes;
  StatusOr<v1::Job> job = client_->watch_job("j1", [&](const v1::Job& update) {
    history_sizes.push_back(update.history_size());
    return true;
  });
  ASSERT_TRUE(job.ok()) << job.status().to_string();
  EXPECT_TRUE(job->done());
  EXPECT_EQ(job->state(), v1::JOB_STATE_SUCCEEDED);
  EXPECT_EQ(calls_of("WatchJob").size(), 2u);
  for (const auto& call : calls_of("WatchJob")) {
    EXPECT_EQ(call.session_key, "route-7");  // the job's session, so the job's replica
    EXPECT_EQ(call.authorization, "Bearer tok-123");
  }
  EXPECT_EQ(history_sizes, (std::vector<int>{1, 1, 2}));  // latest state again after reconnecting
}

TEST(RemoteClient, UnreachableServerIsUnavailable) {
  RemoteOptions options;
  options.address = "127.0.0.1:1";
  options.retry.max_attempts = 2;
  options.retry.initial_backoff = std::chrono::milliseconds(10);
  StatusOr<Client> client = Client::connect_remote(options);
  ASSERT_TRUE(client.ok());
  StatusOr<HealthStatus> health = client->health();
  ASSERT_FALSE(health.ok());
  EXPECT_TRUE(is_unavailable(health.status())) << health.status().to_string();
  StatusOr<v1::Session> session = client->create_session(small_scene());
  ASSERT_FALSE(session.ok());
  EXPECT_TRUE(is_unavailable(session.status()));
}

TEST(RemoteClient, MissingTokenOrCaFileIsNotFound) {
  TempDir dir;
  RemoteOptions options;
  options.address = "127.0.0.1:1";
  options.token_file = (dir / "missing-token").string();
  StatusOr<Client> client = Client::connect_remote(options);
  ASSERT_FALSE(client.ok());
  EXPECT_EQ(client.status().code(), StatusCode::kNotFound);
  options.token_file.clear();
  options.tls_ca_file = (dir / "missing-ca.pem").string();
  EXPECT_EQ(Client::connect_remote(options).status().code(), StatusCode::kNotFound);
}

TEST(RemoteClient, SameModesAsEmbedded) {
  TempDir dir;
  Daemon daemon(MODALFOLDD_PATH, dir.path());
  ASSERT_TRUE(daemon.running()) << daemon.log();
  StatusOr<Client> remote = connect_plain(daemon);
  ASSERT_TRUE(remote.ok());
  StatusOr<HealthStatus> health = remote->health();
  ASSERT_TRUE(health.ok()) << health.status().to_string();
  EXPECT_EQ(*health, HealthStatus::kServing);

  Client embedded = embedded_client();
  StatusOr<v1::Session> remote_session = remote->create_session(small_scene());
  StatusOr<v1::Session> embedded_session = embedded.create_session(small_scene());
  ASSERT_TRUE(remote_session.ok()) << remote_session.status().to_string();
  ASSERT_TRUE(embedded_session.ok());
  StatusOr<ModesResult> remote_modes =
      remote->compute_modes(remote_session->id(), 10, v1::MASS_MODEL_LUMPED);
  StatusOr<ModesResult> embedded_modes =
      embedded.compute_modes(embedded_session->id(), 10, v1::MASS_MODEL_LUMPED);
  ASSERT_TRUE(remote_modes.ok()) << remote_modes.status().to_string();
  ASSERT_TRUE(embedded_modes.ok());
  EXPECT_EQ(remote_modes->eigenvalues, embedded_modes->eigenvalues);
  EXPECT_EQ(remote_modes->rigid_mode_count, embedded_modes->rigid_mode_count);

  StatusOr<std::vector<double>> remote_mode = remote->get_mode(remote_session->id(), 7);
  StatusOr<std::vector<double>> embedded_mode = embedded.get_mode(embedded_session->id(), 7);
  ASSERT_TRUE(remote_mode.ok() && embedded_mode.ok());
  EXPECT_EQ(*remote_mode, *embedded_mode);
  EXPECT_TRUE(remote->delete_session(remote_session->id()).ok());
}

TEST(RemoteClient, MeshFilesGoInlineAndPathsAreRefused) {
  TempDir dir;
  Daemon daemon(MODALFOLDD_PATH, dir.path());
  ASSERT_TRUE(daemon.running()) << daemon.log();
  StatusOr<Client> remote = connect_plain(daemon);
  ASSERT_TRUE(remote.ok());
  v1::Scene scene;
  scene.set_name("from file");
  scene.mutable_mesh()->set_path(std::string(MODALFOLD_EXAMPLES_DIR) + "/meshes/square20x20.obj");
  // The daemon cannot read this machine's files: a path is refused, its content accepted.
  StatusOr<v1::Session> refused = remote->create_session(scene);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(refused.status().message().find("mesh.path"), std::string::npos)
      << refused.status().to_string();
  StatusOr<v1::Scene> sent = with_inline_mesh(scene);
  ASSERT_TRUE(sent.ok()) << sent.status().to_string();
  ASSERT_EQ(sent->mesh().source_case(), v1::Mesh::kInlineMesh);
  StatusOr<v1::Session> session = remote->create_session(*sent);
  ASSERT_TRUE(session.ok()) << session.status().to_string();
  EXPECT_EQ(session->summary().vertex_count(), 441);
}

TEST(RemoteClient, TlsWithACaFile) {
  TempDir dir;
  const std::string key = (dir / "key.pem").string();
  const std::string cert = (dir / "cert.pem").string();
  // A throw-away self-signed certificate for the loopback address (needs the openssl tool).
  const client_test::ProcessResult made = client_test::run_program(
      "/usr/bin/openssl",
      {"req", "-x509", "-newkey", "rsa:2048", "-nodes", "-keyout", key, "-out", cert, "-days", "1",
       "-subj", "/CN=localhost", "-addext", "subjectAltName=IP:127.0.0.1,DNS:localhost"},
      dir.path());
  if (made.exit_code != 0) GTEST_SKIP() << "openssl could not make a certificate: " << made.err;
  Daemon daemon(MODALFOLDD_PATH, dir.path(), {"--tls-cert", cert, "--tls-key", key});
  ASSERT_TRUE(daemon.running()) << daemon.log();

  RemoteOptions options;
  options.address = daemon.address();
  options.tls_ca_file = cert;
  StatusOr<Client> secure = Client::connect_remote(options);
  ASSERT_TRUE(secure.ok()) << secure.status().to_string();
  StatusOr<HealthStatus> health = secure->health();
  ASSERT_TRUE(health.ok()) << health.status().to_string();
  EXPECT_EQ(*health, HealthStatus::kServing);
  StatusOr<v1::Session> session = secure->create_session(small_scene());
  EXPECT_TRUE(session.ok()) << session.status().to_string();

  // Plaintext against a TLS port does not get through.
  RemoteOptions plain;
  plain.address = daemon.address();
  plain.retry.max_attempts = 1;
  plain.deadlines.unary = std::chrono::seconds(5);
  StatusOr<Client> insecure = Client::connect_remote(plain);
  ASSERT_TRUE(insecure.ok());
  EXPECT_FALSE(insecure->health().ok());
}

TEST(RemoteClient, BearerTokenIsSentOnEveryCall) {
  TempDir dir;
  client_test::write_file(dir / "token", "s3cret-token\n");
  Daemon daemon(MODALFOLDD_PATH, dir.path(), {"--auth-token-file", (dir / "token").string()});
  ASSERT_TRUE(daemon.running()) << daemon.log();

  RemoteOptions without;
  without.address = daemon.address();
  StatusOr<Client> anonymous = Client::connect_remote(without);
  ASSERT_TRUE(anonymous.ok());
  StatusOr<std::vector<v1::Session>> refused = anonymous->list_sessions();
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kUnauthenticated) << refused.status().to_string();

  RemoteOptions with = without;
  with.token_file = (dir / "token").string();
  StatusOr<Client> authorised = Client::connect_remote(with);
  ASSERT_TRUE(authorised.ok());
  StatusOr<v1::Session> session = authorised->create_session(small_scene());
  ASSERT_TRUE(session.ok()) << session.status().to_string();
  StatusOr<ModesResult> modes = authorised->compute_modes(session->id(), 8, v1::MASS_MODEL_LUMPED);
  EXPECT_TRUE(modes.ok()) << modes.status().to_string();
  StatusOr<std::vector<v1::Session>> listed = authorised->list_sessions();
  ASSERT_TRUE(listed.ok());
  EXPECT_EQ(listed->size(), 1u);
}

}  // namespace
}  // namespace modalfold
