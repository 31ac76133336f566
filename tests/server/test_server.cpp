#include "test_server.h"

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

namespace modalfold::server::testing {

ServerOptions test_options() {
  spdlog::set_level(spdlog::level::warn);
  ServerOptions options;
  options.listen = "127.0.0.1:0";
  options.service.workers = 2;
  options.service.max_sessions = 32;
  options.service.max_vertices = 5000;
  options.service.max_queued_jobs = 32;
  options.service.shutdown_grace = std::chrono::seconds(2);
  return options;
}

std::unique_ptr<TestServer> TestServer::start(ServerOptions options) {
  auto started = ModalFoldServer::BuildAndStart(options);
  EXPECT_TRUE(started.ok()) << started.status().to_string();
  if (!started.ok()) return nullptr;
  auto out = std::unique_ptr<TestServer>(new TestServer());
  out->server_ = std::move(started).value();
  if (!options.listen.empty()) {
    out->channel_ = grpc::CreateChannel(out->target(), grpc::InsecureChannelCredentials());
  } else {
    out->channel_ = out->server_->in_process_channel();
  }
  return out;
}

std::unique_ptr<v1::ModalFold::Stub> TestServer::stub() { return v1::ModalFold::NewStub(channel_); }

v1::Scene small_scene(int cells) {
  v1::Scene scene;
  scene.set_name("test sheet");
  v1::RectangleGenerator* r = scene.mutable_mesh()->mutable_rectangle();
  r->set_width(0.2);
  r->set_height(0.2);
  r->set_nx(cells);
  r->set_ny(cells);
  return scene;
}

std::unique_ptr<grpc::ClientContext> expiring_context(std::chrono::milliseconds timeout) {
  auto ctx = std::make_unique<grpc::ClientContext>();
  ctx->set_deadline(std::chrono::system_clock::now() + timeout);
  return ctx;
}

std::unique_ptr<grpc::ClientContext> context(std::chrono::milliseconds timeout) {
  return expiring_context(modalfold::testing::scaled(timeout));
}

v1::Session create_session(v1::ModalFold::Stub& stub, const v1::Scene& scene) {
  v1::CreateSessionRequest request;
  *request.mutable_scene() = scene;
  v1::Session session;
  auto ctx = context();
  const grpc::Status status = stub.CreateSession(ctx.get(), request, &session);
  EXPECT_TRUE(status.ok()) << status.error_message();
  return session;
}

StreamResult<v1::ComputeModesEvent> compute_modes(v1::ModalFold::Stub& stub,
                                                  const std::string& session_id, int count) {
  v1::ComputeModesRequest request;
  request.set_session_id(session_id);
  request.set_count(count);
  auto ctx = context();
  auto reader = stub.ComputeModes(ctx.get(), request);
  return read_all(*reader);
}

std::string get_mode_bytes(v1::ModalFold::Stub& stub, const std::string& session_id, int mode,
                           int chunk_values) {
  v1::GetModeRequest request;
  request.set_session_id(session_id);
  request.set_mode(mode);
  request.set_chunk_values(chunk_values);
  auto ctx = context();
  auto reader = stub.GetMode(ctx.get(), request);
  auto result = read_all(*reader);
  EXPECT_TRUE(result.status.ok()) << result.status.error_message();
  std::string bytes;
  for (const auto& chunk : result.events) bytes += chunk.values();
  return bytes;
}

v1::ExtrapolateRequest extrapolate_request(const std::string& session_id, int mode, double degrees,
                                           int steps) {
  v1::ExtrapolateRequest request;
  request.set_session_id(session_id);
  request.add_modes()->set_mode(mode);
  request.mutable_schedule()->set_max_linearised_fold_angle_deg(degrees);
  request.mutable_schedule()->set_steps(steps);
  request.mutable_schedule()->set_fixed_steps(true);
  return request;
}

v1::StartDesignJobRequest design_request(const std::string& session_id, int iterations) {
  v1::StartDesignJobRequest request;
  request.set_session_id(session_id);
  request.mutable_spec()->add_modes(6);
  request.mutable_spec()->add_modes(7);
  v1::SphereTarget* sphere = request.mutable_spec()->mutable_objective()->mutable_sphere();
  for (int a = 0; a < 3; ++a) sphere->add_center(0);
  sphere->set_radius(0.09);
  request.mutable_spec()->set_max_iterations(iterations);
  return request;
}

}  // namespace modalfold::server::testing
