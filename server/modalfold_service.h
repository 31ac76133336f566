#pragma once
/// The modalfold.v1.ModalFold service: a thin adapter. Each handler checks auth, validates
/// the request (request_plans.h), converts to core, runs core — on the WorkerPool for
/// anything long (modes, extrapolation, design), never on the RPC thread — converts back
/// (convert.h) and finishes with a mapped status (status_mapping.h). One log line per RPC.
///
/// Work done on the RPC thread: CreateSession (scene conversion and Sheet construction,
/// linear in the mesh size), GetMode (a copy or one strain map of a cached mode), lists,
/// lookups. ComputeModes / Extrapolate stream from a worker (streaming_call.h); design runs
/// as a job (job_runner.h). Extrapolate and StartDesignJob compute modes on demand when the
/// session's cache does not cover the highest mode asked for (at least 20).
/// The mode cache is per mass model; solver overrides only apply when modes are computed.
/// Before a computation: the server's caps (admission.h), then the session's computation
/// lease and the computation's memory reservation, both waited for on the RPC thread (a
/// stream) or in the job (a design), cancellably, and held until the computation ends.

#include <atomic>
#include <memory>

#include "modalfold/v1/service.grpc.pb.h"
#include "server/admission.h"
#include "server/auth.h"
#include "server/computation_registry.h"
#include "server/job_runner.h"
#include "server/session_store.h"
#include "server/stream_watchdog.h"
#include "server/streaming_call.h"
#include "server/tenants.h"
#include "server/worker_pool.h"

namespace modalfold::server {

class RpcLog;

class ModalFoldService final : public v1::ModalFold::Service {
 public:
  /// `max_computations_per_tenant`: streaming computations and design jobs in flight per
  /// tenant (0 = no per-tenant cap; tenants.h).
  ModalFoldService(SessionStore& sessions, JobRunner& jobs, WorkerPool& pool,
                   TokenAuthenticator auth, Admission& admission, StreamWatchdog& watchdog,
                   int max_computations_per_tenant = 0);

  /// New calls get UNAVAILABLE from now on; calls in flight go on.
  void refuse_new_calls();
  /// Cancels the streaming computations in flight (their calls end CANCELLED).
  void cancel_computations();
  /// Calls inside a handler now (streams until their last message is written).
  int calls_in_flight() const { return calls_in_flight_.load(); }
  /// Streaming computations in flight (queued or running on the pool).
  int running_computations() const { return computations_.active(); }

  grpc::Status CreateSession(grpc::ServerContext* context, const v1::CreateSessionRequest* request,
                             v1::Session* response) override;
  grpc::Status GetSession(grpc::ServerContext* context, const v1::GetSessionRequest* request,
                          v1::Session* response) override;
  grpc::Status ListSessions(grpc::ServerContext* context, const v1::ListSessionsRequest* request,
                            v1::ListSessionsResponse* response) override;
  grpc::Status DeleteSession(grpc::ServerContext* context, const v1::DeleteSessionRequest* request,
                             v1::DeleteSessionResponse* response) override;
  grpc::Status ComputeModes(grpc::ServerContext* context, const v1::ComputeModesRequest* request,
                            grpc::ServerWriter<v1::ComputeModesEvent>* writer) override;
  grpc::Status GetMode(grpc::ServerContext* context, const v1::GetModeRequest* request,
                       grpc::ServerWriter<v1::ArrayChunk>* writer) override;
  grpc::Status Extrapolate(grpc::ServerContext* context, const v1::ExtrapolateRequest* request,
                           grpc::ServerWriter<v1::ExtrapolateEvent>* writer) override;
  grpc::Status StartDesignJob(grpc::ServerContext* context,
                              const v1::StartDesignJobRequest* request, v1::Job* response) override;
  grpc::Status GetJob(grpc::ServerContext* context, const v1::GetJobRequest* request,
                      v1::Job* response) override;
  grpc::Status ListJobs(grpc::ServerContext* context, const v1::ListJobsRequest* request,
                        v1::ListJobsResponse* response) override;
  grpc::Status CancelJob(grpc::ServerContext* context, const v1::CancelJobRequest* request,
                         v1::Job* response) override;
  grpc::Status DeleteJob(grpc::ServerContext* context, const v1::DeleteJobRequest* request,
                         v1::DeleteJobResponse* response) override;
  grpc::Status WatchJob(grpc::ServerContext* context, const v1::WatchJobRequest* request,
                        grpc::ServerWriter<v1::Job>* writer) override;

 private:
  /// Auth (the tenant goes to RpcLog::tenant()), shutdown check, exception barrier and the
  /// log line around `body`.
  template <class Body>
  grpc::Status handle(const char* method, grpc::ServerContext* context, const std::string& id,
                      Body&& body);
  /// Looks the session up (INVALID_ARGUMENT if the id is empty, NOT_FOUND if unknown or
  /// another tenant's).
  StatusOr<std::shared_ptr<SessionState>> find_session(const std::string& id,
                                                       const std::string& tenant);
  /// --max-job-seconds and the idle-stream watchdog, for run_streaming_call.
  StreamLimits stream_limits();

  SessionStore& sessions_;
  JobRunner& jobs_;
  WorkerPool& pool_;
  const TokenAuthenticator auth_;
  Admission& admission_;
  StreamWatchdog& watchdog_;
  ComputationRegistry computations_;
  TenantComputations tenant_computations_;
  std::atomic<bool> shutting_down_{false};
  std::atomic<int> calls_in_flight_{0};
};

}  // namespace modalfold::server
