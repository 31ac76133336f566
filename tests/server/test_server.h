#pragma once
// Helpers of the server tests: a ModalFoldServer on an ephemeral loopback port, stubs,
// small scenes and stream readers (test_support.h: temporary directories, polling).

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "modalfold/v1/service.grpc.pb.h"
#include "server/modalfold_server.h"
#include "test_support.h"

namespace modalfold::server::testing {

/// Options for tests: loopback port 0, 2 workers, small limits, warn-level logs.
ServerOptions test_options();

/// A running server and a plaintext channel to it over loopback TCP.
class TestServer {
 public:
  static std::unique_ptr<TestServer> start(ServerOptions options = test_options());
  ModalFoldServer& server() { return *server_; }
  std::string target() const { return "127.0.0.1:" + std::to_string(server_->port()); }
  std::unique_ptr<v1::ModalFold::Stub> stub();
  std::shared_ptr<grpc::Channel> channel() { return channel_; }

 private:
  std::unique_ptr<ModalFoldServer> server_;
  std::shared_ptr<grpc::Channel> channel_;
};

/// A 0.2 m square of cells x cells (uniform pattern), default material, free.
v1::Scene small_scene(int cells = 6);

/// A context whose deadline is `timeout` from now, scaled (support/time_scale.h): the deadline
/// bounds a call that should end before it.
std::unique_ptr<grpc::ClientContext> context(
    std::chrono::milliseconds timeout = std::chrono::seconds(30));
/// A context whose deadline is `timeout` from now, not scaled: for a call meant to run into it
/// (the deadline is what the test checks, and a scaled one would only make it wait longer).
std::unique_ptr<grpc::ClientContext> expiring_context(std::chrono::milliseconds timeout);

/// CreateSession, asserting success; returns the session.
v1::Session create_session(v1::ModalFold::Stub& stub, const v1::Scene& scene = small_scene());

template <class Event>
struct StreamResult {
  std::vector<Event> events;
  grpc::Status status;
};

template <class Event>
StreamResult<Event> read_all(grpc::ClientReader<Event>& reader) {
  StreamResult<Event> out;
  Event event;
  while (reader.Read(&event)) out.events.push_back(event);
  out.status = reader.Finish();
  return out;
}

StreamResult<v1::ComputeModesEvent> compute_modes(v1::ModalFold::Stub& stub,
                                                  const std::string& session_id, int count);
/// The whole mode vector via GetMode (chunks concatenated), as raw little-endian bytes.
std::string get_mode_bytes(v1::ModalFold::Stub& stub, const std::string& session_id, int mode,
                           int chunk_values = 0);

/// A modest extrapolation of `mode` to `degrees`, in `steps` fixed steps.
v1::ExtrapolateRequest extrapolate_request(const std::string& session_id, int mode = 6,
                                           double degrees = 30, int steps = 3);

/// A short design job: modes 6 and 7 fitted to a sphere of radius 0.09 m at the origin (a
/// sheet of small_scene bends into it), `iterations` L-BFGS iterations at most.
v1::StartDesignJobRequest design_request(const std::string& session_id, int iterations = 3);

}  // namespace modalfold::server::testing
