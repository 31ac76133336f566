#pragma once
/// The running server: owns the session store, the worker pool, the job runner, the
/// service and the grpc::Server, wired from ServerOptions. Health checking (grpc.health.v1,
/// SERVING for "" and "modalfold.v1.ModalFold") and server reflection are on; with tokens,
/// every call to the main port needs one (auth.h), health and reflection included. With
/// --health-listen a second grpc::Server serves health alone: plaintext, no token, requests
/// of at most kHealthMaxReceiveBytes (larger ones are RESOURCE_EXHAUSTED, never parsed; one
/// past the guard's limits has its connection closed), for probes and load balancers that
/// hold no secret. Its connections come through a HealthPortGuard, which listens there.
///
/// Shutdown order: drain — health NOT_SERVING (still answered, so probes and proxies see
/// the replica leave), new ModalFold calls refused (UNAVAILABLE), calls in flight and jobs
/// go on — for up to `shutdown_grace` or until no call is in flight; then the streaming
/// computations and jobs still running are cancelled, grpc::Server::Shutdown gives their
/// calls a second to end, the pool is drained and joined, and sessions'
/// last-use stamps are flushed.
///
/// gRPC limits (docs/operations.md): a ResourceQuota caps the threads serving calls
/// (max_rpc_threads) and gRPC's buffer memory (kRpcMemoryShare of the budget), each
/// connection carries at most max_concurrent_streams calls, client keepalive pings more
/// often than kMinClientPingInterval are refused (the connection is closed after a few), idle
/// connections are pinged and dropped when they do not answer, and requests above
/// max_receive_bytes are refused before they are parsed.

#include <grpcpp/channel.h>
#include <grpcpp/generic/async_generic_service.h>
#include <grpcpp/server.h>

#include <memory>
#include <mutex>

#include "core/common/status.h"
#include "server/health_port_guard.h"
#include "server/server_options.h"

namespace modalfold::server {

class SessionStore;
class MemoryBudget;
class Admission;
class StreamWatchdog;
class WorkerPool;
class JobRunner;
class ModalFoldService;

class ModalFoldServer {
 public:
  /// Loads the data dir, starts the workers and the gRPC server. With options.listen empty no
  /// port is opened (use in_process_channel()). Errors: bad options, unreadable TLS or token
  /// files, a port that cannot be bound.
  static StatusOr<std::unique_ptr<ModalFoldServer>> BuildAndStart(const ServerOptions& options);
  ~ModalFoldServer();  ///< shutdown() if not done yet
  ModalFoldServer(const ModalFoldServer&) = delete;
  ModalFoldServer& operator=(const ModalFoldServer&) = delete;

  /// The port actually bound (useful with port 0), or 0 without a listener.
  int port() const { return port_; }
  /// The health port bound (--health-listen), or 0 without one.
  int health_port() const { return health_guard_ ? health_guard_->port() : 0; }
  /// A channel to this server that does not touch the network.
  std::shared_ptr<grpc::Channel> in_process_channel();
  /// Graceful shutdown (see above). Idempotent; safe to call from any thread but a handler.
  void shutdown();
  /// The drain's start alone (idempotent; shutdown() does it too): health NOT_SERVING and
  /// new calls refused while calls in flight go on. Lets tests observe the drain.
  void begin_drain();

  /// For tests: streaming computations still in flight.
  int running_computations() const;
  /// For tests: calls inside a handler (a call waiting for its session counts).
  int calls_in_flight() const;
  SessionStore& sessions() { return *sessions_; }
  MemoryBudget& memory_budget() { return *budget_; }

 private:
  ModalFoldServer() = default;

  ServerOptions options_;
  // Before the pool and the jobs: queued tasks hold reservations against the budget.
  std::unique_ptr<MemoryBudget> budget_;
  std::unique_ptr<Admission> admission_;
  std::unique_ptr<StreamWatchdog> watchdog_;
  std::unique_ptr<SessionStore> sessions_;
  std::unique_ptr<WorkerPool> pool_;
  std::unique_ptr<JobRunner> jobs_;
  std::unique_ptr<ModalFoldService> service_;
  std::unique_ptr<grpc::Server> server_;
  /// The health server's answer to every other method (outlives the server).
  std::unique_ptr<grpc::CallbackGenericService> health_unmatched_;
  std::unique_ptr<grpc::Server> health_server_;  ///< null without --health-listen
  /// Listens on --health-listen and relays to health_server_ (so it is destroyed first).
  std::unique_ptr<HealthPortGuard> health_guard_;
  int port_ = 0;
  std::mutex shutdown_mutex_;
  bool shut_down_ = false;
  std::mutex drain_mutex_;  ///< separate: begin_drain() runs inside shutdown()'s lock
  bool draining_ = false;
};

}  // namespace modalfold::server
