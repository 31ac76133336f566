#pragma once
/// Client of the modalfold.v1.ModalFold service: one typed method per RPC, over a remote
/// channel (host:port, optional TLS and bearer token) or a channel the caller opened (the
/// CLI's in-process server, client/embedded_client.h). Blocking calls; streams report through
/// callbacks that return false to cancel. Errors come back as modalfold::Status (see
/// rpc_status.h). Prints nothing. Needs only gRPC and the generated proto code: this header
/// and the library are what `cmake --install` ships (find_package(modalfold) ->
/// modalfold::client).

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "modalfold/v1/service.pb.h"

namespace grpc {
class Channel;
}

namespace modalfold {

/// Deadline of every call, counted from its start.
struct CallDeadlines {
  std::chrono::milliseconds unary{std::chrono::seconds(30)};
  /// ComputeModes, GetMode, Extrapolate. WatchJob reconnects when its stream times out.
  std::chrono::milliseconds stream{std::chrono::minutes(10)};
};

/// Exponential backoff for idempotent unary calls (and WatchJob reconnects) on UNAVAILABLE.
struct RetryPolicy {
  int max_attempts = 4;  ///< including the first; 1 = no retries
  std::chrono::milliseconds initial_backoff{200};
  double multiplier = 2.0;
  std::chrono::milliseconds max_backoff{std::chrono::seconds(5)};
};

struct RemoteOptions {
  std::string address;      ///< host:port
  std::string tls_ca_file;  ///< PEM root certificates; empty = plaintext
  /// File holding a bearer token (surrounding whitespace ignored); empty = none. Sent as
  /// `authorization: Bearer <token>` on every call.
  std::string token_file;
  CallDeadlines deadlines;
  RetryPolicy retry;
};

/// A channel opened by the caller, e.g. to a server in this process.
struct ChannelOptions {
  std::shared_ptr<grpc::Channel> channel;
  std::string target;  ///< names the server in messages
  /// Kept alive as long as the client: whatever the channel needs (the in-process server).
  std::shared_ptr<void> owner;
  /// The server runs in this process, so it reads mesh files by path (is_embedded()).
  bool in_process = false;
  CallDeadlines deadlines;
  RetryPolicy retry;
};

/// Outcome of ComputeModes (docs/model.md#linear-modes): ascending eigenvalues, rigid ones first.
struct ModesResult {
  v1::MassModel mass = v1::MASS_MODEL_LUMPED;
  std::vector<double> eigenvalues;  ///< [s^-2] (lumped mass) or [N/m] (mass-free)
  int rigid_mode_count = 0;
  std::vector<double> residuals;  ///< relative ||K u - lambda M u|| / ||K u|| per mode
  double seconds = 0.0;
  double shift = 0.0;
  std::vector<std::vector<int>> degenerate_groups;  ///< mode indices of (near-)equal eigenvalues
  bool cached = false;                              ///< served from the session's cache
};

/// A phase change or eigensolver progress while modes are computed.
struct ModesProgress {
  std::string phase;  ///< "assemble" | "factorize" | "eigensolve"
  int iterations = 0;
};

/// One Newton iteration inside an extrapolation step.
struct ExtrapolationProgress {
  int step = 0;
  int iteration = 0;
  double energy = 0.0;    ///< [J]
  double residual = 0.0;  ///< nondimensional
  /// 0: the sheet's own grid; k >= 1: the k-th nested coarser grid of a coarse start, whose
  /// energy is that grid's fold's (docs/model.md#coarse-starts).
  int coarse_level = 0;
};

/// The last event of an extrapolation.
struct ExtrapolationSummary {
  int steps = 0;
  int total_newton_iterations = 0;
  int total_coarse_newton_iterations = 0;  ///< of coarse starts (StepRecord)
  bool completed = false;                  ///< reached the end of the schedule
  std::string failure;                     ///< why it stopped early, when !completed
  double seconds = 0.0;
  double coefficient_per_degree = 0.0;
};

enum class HealthStatus { kUnknown, kServing, kNotServing, kServiceUnknown };
const char* health_status_name(HealthStatus status);

/// Callbacks return false to cancel the call (the method then returns kCancelled).
using ModesProgressCallback = std::function<bool(const ModesProgress&)>;
/// Steps as they come off the wire; `positions` is set (3n, centred) when the request asked
/// for positions in that step. client/core_convert.h turns a step into core's StepRecord.
using StepCallback = std::function<bool(const v1::Step&)>;
using ExtrapolationProgressCallback = std::function<bool(const ExtrapolationProgress&)>;
using JobCallback = std::function<bool(const v1::Job&)>;

class Client {
 public:
  /// Opens a channel to a server (no connection attempt yet: the first call connects).
  /// Fails with kNotFound / kInvalidArgument when the CA or token file is unreadable or empty.
  static StatusOr<Client> connect_remote(const RemoteOptions& options);
  /// Calls over `options.channel`; kInvalidArgument when it is null.
  static StatusOr<Client> over_channel(ChannelOptions options);

  Client(Client&&) noexcept;
  Client& operator=(Client&&) noexcept;
  ~Client();

  /// "host:port" or the ChannelOptions target ("embedded" for the CLI's server), for messages.
  const std::string& target() const;
  /// The server runs in this process (ChannelOptions::in_process).
  bool is_embedded() const;

  // ---- sessions ----
  /// Sends the scene as it is. A remote server refuses a mesh given by file path (it cannot
  /// see this machine's files): send it inline (client/mesh_upload.h). The session id is
  /// chosen here (random) and sent as the routing key, so behind a proxy that hashes on it the
  /// session is created where its later calls go (server/ids.h). Every session call carries
  /// the session's routing key: the one the server returned, else the id itself.
  StatusOr<v1::Session> create_session(const v1::Scene& scene);
  StatusOr<v1::Session> get_session(const std::string& session_id);
  /// Every session, following next_page_token to the end.
  StatusOr<std::vector<v1::Session>> list_sessions();
  Status delete_session(const std::string& session_id);

  // ---- modes ----
  /// `count` eigenpairs including the rigid ones; `settings` override the scene's solver
  /// settings for this call (default: none).
  StatusOr<ModesResult> compute_modes(const std::string& session_id, int count, v1::MassModel mass,
                                      const v1::SolverSettings& settings = {},
                                      const ModesProgressCallback& on_progress = {});
  /// Mode `mode` (spectrum index, rigid included) reassembled from its chunks: 3n values in
  /// position space, one per hinge (or three per triangle) in strain space.
  StatusOr<std::vector<double>> get_mode(const std::string& session_id, int mode,
                                         v1::ModeSpace space = v1::MODE_SPACE_POSITION,
                                         v1::MassModel mass = v1::MASS_MODEL_LUMPED);

  // ---- extrapolation ----
  StatusOr<ExtrapolationSummary> extrapolate(const v1::ExtrapolateRequest& request,
                                             const StepCallback& on_step = {},
                                             const ExtrapolationProgressCallback& on_progress = {});

  // ---- inverse design jobs ----
  // Job calls carry the routing key of the job's session: known from a Job this client has
  // seen, or read from the job id ("<session id>-...", server/ids.h), so a fresh process that
  // only has the id still reaches the job's replica.
  StatusOr<v1::Job> start_design_job(const std::string& session_id, const v1::DesignSpec& spec);
  StatusOr<v1::Job> get_job(const std::string& job_id);
  /// Every job (of one session when `session_id` is not empty), all pages.
  StatusOr<std::vector<v1::Job>> list_jobs(const std::string& session_id = {});
  StatusOr<v1::Job> cancel_job(const std::string& job_id);
  /// Removes the job's record on the server (a job not done is cancelled first).
  Status delete_job(const std::string& job_id);
  /// Calls `on_update` with the latest state, then with every change, and returns the final
  /// (done) job. Reconnects and resumes when the stream breaks with UNAVAILABLE or times out
  /// (WatchJob always sends the latest state first), giving up after RetryPolicy::max_attempts
  /// consecutive failed connections. Returning false from `on_update` stops watching (the job
  /// keeps running) and returns kCancelled.
  StatusOr<v1::Job> watch_job(const std::string& job_id, const JobCallback& on_update = {});

  // ---- health (grpc.health.v1) ----
  /// Serving status of `service` ("" = the server as a whole).
  StatusOr<HealthStatus> health(const std::string& service = {});

 private:
  struct Impl;
  explicit Client(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace modalfold
