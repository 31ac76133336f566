#include "server/modalfold_service.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <exception>
#include <optional>

#include "core/common/enum_table.h"
#include "core/folding/extrapolation.h"
#include "core/model/sheet.h"
#include "core/modes/strain_space_mode.h"
#include "scene/solver_settings.h"
#include "server/convert.h"
#include "server/design_task.h"
#include "server/ids.h"
#include "server/memory_estimate.h"
#include "server/request_plans.h"
#include "server/rpc_log.h"
#include "server/session_modes.h"
#include "server/status_mapping.h"
#include "server/streaming_call.h"

namespace modalfold::server {
namespace {

constexpr std::chrono::milliseconds kWatchPollInterval{200};

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

const char* phase_name(ModePhase phase) {
  static constexpr TableRow<ModePhase, const char*> kNames[] = {
      {ModePhase::kAssemble, "assemble"},
      {ModePhase::kFactorize, "factorize"},
      {ModePhase::kEigensolve, "eigensolve"},
      {ModePhase::kDone, "done"}};
  return lookup_or(kNames, phase, "unknown");
}

grpc::Status invalid(const Status& status) { return to_grpc_status(status); }

/// The answer of a call whose reply is one job: its error, or the job as `response`.
grpc::Status reply_with(StatusOr<v1::Job> job, v1::Job& response) {
  if (!job.ok()) return to_grpc_status(job.status());
  response = std::move(job).value();
  return grpc::Status::OK;
}

/// A call waits for admission until its deadline (kMaxAdmissionWait at most) or its cancel.
AdmissionWait wait_of(grpc::ServerContext& context) {
  const auto now = std::chrono::steady_clock::now();
  const auto left = context.deadline() - std::chrono::system_clock::now();
  using Steady = std::chrono::steady_clock;
  const auto until = left > kMaxAdmissionWait
                         ? now + kMaxAdmissionWait
                         : now + std::chrono::duration_cast<Steady::duration>(left);
  return AdmissionWait{until, [&context] { return context.IsCancelled(); }};
}

void set_limits(const AppliedLimits& applied, v1::AppliedLimits& out) {
  out.set_threads(applied.threads);
  out.set_threads_requested(applied.threads_requested);
  out.set_threads_clamped(applied.threads_clamped());
}

/// What a streaming computation's task holds while it lives, and gives back when it ends
/// (however slowly its stream is read). The session is declared first, so it is destroyed
/// last: its lease must not outlive it (a closure's captures have no such order).
struct Admitted {
  std::shared_ptr<SessionState> session;
  ComputationLease::HeldPtr lease;
  std::shared_ptr<TenantComputations::Slot> slot;
  MemoryReservationPtr memory;
};

/// A slow reader of Extrapolate may lose an intermediate step's positions (event_queue.h),
/// unless it asked for `every_position`: then the computation waits for it.
PayloadShedding<v1::ExtrapolateEvent> step_positions_shedding(bool every_position) {
  return {[](const v1::ExtrapolateEvent& event) {
            return event.has_step() && event.step().has_positions();
          },
          [](v1::ExtrapolateEvent& event) {
            event.mutable_step()->clear_positions();
            event.mutable_step()->set_positions_dropped(true);
          },
          every_position};
}

bool modes_cached(const SessionState& session, const ModeOptions& options) {
  const auto modes = session.modes(options.mass);
  return modes && modes->vectors.cols() >= options.count;
}

/// An admitted Extrapolate's computation, on its worker: the modes (cached or computed),
/// then the steps, each streamed as it is done, then the summary.
Status run_extrapolation(SessionStore& sessions, SessionState& session,
                         const ExtrapolationPlan& plan, const AppliedLimits& limits,
                         std::int64_t reserved_bytes, StreamSink<v1::ExtrapolateEvent>& sink) {
  using Event = v1::ExtrapolateEvent;
  const auto start = std::chrono::steady_clock::now();
  auto modes = ensure_modes(sessions, session, plan.mode_options,
                            [&](const ModeProgress&) { return sink.keep_going(); });
  if (!modes.ok()) return modes.status();

  const auto step_event = [&](const StepRecord& record, bool with_positions) {
    Event event;
    *event.mutable_step() = to_step(record, with_positions, plan.precision);
    return event;
  };
  // With positions every k-th step "and always the last", a step without positions is held
  // back until the next one shows it was not the last.
  std::optional<StepRecord> held;
  int current_step = 1;
  ExtrapolationCallbacks callbacks;
  callbacks.on_iteration = [&](const NewtonIterationInfo& info) {
    Event event;
    v1::NewtonProgress* progress = event.mutable_progress();
    progress->set_step(current_step);
    progress->set_iteration(info.iteration);
    progress->set_energy(info.energy);
    progress->set_residual(info.residual);
    progress->set_coarse_level(info.coarse_level);
    sink.emit(std::move(event), Delivery::kLatest);
    return sink.keep_going();
  };
  callbacks.on_step = [&](const StepRecord& record) {
    current_step = record.step + 1;
    if (plan.positions_every <= 0) return sink.emit(step_event(record, false));
    if (held) {
      if (!sink.emit(step_event(*held, false))) return false;
      held.reset();
    }
    if (record.step % plan.positions_every == 0) return sink.emit(step_event(record, true));
    held = record;
    return sink.keep_going();
  };
  auto result = extrapolate(*session.sheet(), *modes->modes, plan.request, callbacks);
  if (!result.ok()) return result.status();
  if (held && !sink.emit(step_event(*held, true))) return cancelled("the stream was closed");
  if (result->failure.code() == StatusCode::kResourceExhausted) {
    // Over the runtime limit for what contact decides (the solve stopped before
    // allocating it): the call ends as --max-job-seconds ends one, after its steps.
    return {StatusCode::kResourceExhausted,
            fmt::format("Extrapolate stopped at {} (contact's share of its memory estimate of {} "
                        "and what the memory budget could add to it then: how much of the sheet "
                        "comes into contact is not known before the fold); the steps sent so far "
                        "are its partial result",
                        result->failure.message(), format_bytes(reserved_bytes))};
  }
  Event summary;
  *summary.mutable_summary() = to_summary(*result, seconds_since(start));
  set_limits(limits, *summary.mutable_summary()->mutable_limits());
  sink.emit(std::move(summary));
  sessions.touch(session);
  return Status{};
}

}  // namespace

ModalFoldService::ModalFoldService(SessionStore& sessions, JobRunner& jobs, WorkerPool& pool,
                                   TokenAuthenticator auth, Admission& admission,
                                   StreamWatchdog& watchdog, int max_computations_per_tenant)
    : sessions_(sessions),
      jobs_(jobs),
      pool_(pool),
      auth_(std::move(auth)),
      admission_(admission),
      watchdog_(watchdog),
      tenant_computations_(max_computations_per_tenant,
                           own_caps(auth_.tenants(), &TenantQuotaOverrides::computations)) {}

void ModalFoldService::refuse_new_calls() { shutting_down_.store(true); }

void ModalFoldService::cancel_computations() { computations_.cancel_all(); }

template <class Body>
grpc::Status ModalFoldService::handle(const char* method, grpc::ServerContext* context,
                                      const std::string& id, Body&& body) {
  RpcLog log(method, id);
  // Counted before the shutdown check: a drain that sees no call in flight after
  // refuse_new_calls() cannot miss one that is about to start work.
  struct InFlight {
    std::atomic<int>& count;
    explicit InFlight(std::atomic<int>& c) : count(c) { ++count; }
    ~InFlight() { --count; }
  } in_flight(calls_in_flight_);
  if (shutting_down_.load()) {
    return log.finish({grpc::StatusCode::UNAVAILABLE, "the server is shutting down"});
  }
  std::string tenant;
  if (grpc::Status auth = auth_.authenticate(*context, &tenant); !auth.ok())
    return log.finish(auth);
  log.set_tenant(std::move(tenant));
  try {
    return log.finish(body(log));
  } catch (const std::exception& e) {
    return log.finish({grpc::StatusCode::INTERNAL, fmt::format("unexpected error: {}", e.what())});
  } catch (...) {
    return log.finish({grpc::StatusCode::INTERNAL, "unexpected error"});
  }
}

StreamLimits ModalFoldService::stream_limits() {
  return StreamLimits{admission_.limits().max_job_duration, &watchdog_};
}

StatusOr<std::shared_ptr<SessionState>> ModalFoldService::find_session(const std::string& id,
                                                                       const std::string& tenant) {
  MODALFOLD_RETURN_IF_ERROR(check_id_given("session_id", id));
  return sessions_.get(id, tenant);
}

// ---- sessions ----

grpc::Status ModalFoldService::CreateSession(grpc::ServerContext* context,
                                             const v1::CreateSessionRequest* request,
                                             v1::Session* response) {
  return handle("CreateSession", context, "", [&](RpcLog& log) {
    if (!request->has_scene()) return invalid(invalid_argument("scene: must be given"));
    // The routing key the client sent is the id it proposes (see ids.h); none: we choose.
    std::string proposed_id;
    const auto& metadata = context->client_metadata();
    if (const auto found = metadata.find(kSessionMetadataKey); found != metadata.end()) {
      proposed_id.assign(found->second.data(), found->second.size());
      if (proposed_id.empty()) {
        return invalid(invalid_argument(fmt::format(
            "{}: empty; send a session id (32 lower-case hex digits) or no such metadata",
            kSessionMetadataKey)));
      }
    }
    if (Status s = admission_.check_scene(request->scene()); !s.ok()) return to_grpc_status(s);
    auto building = admission_.reserve_session(request->scene(), log.tenant(), wait_of(*context));
    if (!building.ok()) return to_grpc_status(building.status());
    auto session = sessions_.create(request->scene(), proposed_id, log.tenant());
    if (!session.ok()) return to_grpc_status(session.status());
    log.set_id((*session)->id());
    *response = (*session)->snapshot();
    return grpc::Status::OK;
  });
}

grpc::Status ModalFoldService::GetSession(grpc::ServerContext* context,
                                          const v1::GetSessionRequest* request,
                                          v1::Session* response) {
  return handle("GetSession", context, request->session_id(), [&](RpcLog& log) {
    auto session = find_session(request->session_id(), log.tenant());
    if (!session.ok()) return to_grpc_status(session.status());
    *response = (*session)->snapshot();
    return grpc::Status::OK;
  });
}

grpc::Status ModalFoldService::ListSessions(grpc::ServerContext* context,
                                            const v1::ListSessionsRequest* request,
                                            v1::ListSessionsResponse* response) {
  return handle("ListSessions", context, "", [&](RpcLog& log) {
    if (Status s = check_page_size("page_size", request->page_size()); !s.ok()) return invalid(s);
    std::string next;
    for (auto& session :
         sessions_.list(request->page_size(), request->page_token(), &next, log.tenant())) {
      *response->add_sessions() = std::move(session);
    }
    response->set_next_page_token(next);
    return grpc::Status::OK;
  });
}

grpc::Status ModalFoldService::DeleteSession(grpc::ServerContext* context,
                                             const v1::DeleteSessionRequest* request,
                                             v1::DeleteSessionResponse*) {
  return handle("DeleteSession", context, request->session_id(), [&](RpcLog& log) {
    if (Status s = check_id_given("session_id", request->session_id()); !s.ok()) return invalid(s);
    if (Status s = sessions_.remove(request->session_id(), log.tenant()); !s.ok()) {
      return to_grpc_status(s);
    }
    jobs_.cancel_session(request->session_id(), "the session was deleted");
    return grpc::Status::OK;
  });
}

// ---- modes ----

grpc::Status ModalFoldService::ComputeModes(grpc::ServerContext* context,
                                            const v1::ComputeModesRequest* request,
                                            grpc::ServerWriter<v1::ComputeModesEvent>* writer) {
  return handle("ComputeModes", context, request->session_id(), [&](RpcLog& log) {
    auto found = find_session(request->session_id(), log.tenant());
    if (!found.ok()) return to_grpc_status(found.status());
    std::shared_ptr<SessionState> session = *found;
    auto plan =
        plan_compute_modes(*request, session->snapshot().scene(), mode_limit(*session->sheet()));
    if (!plan.ok()) return to_grpc_status(plan.status());
    auto applied = admission_.cap(*plan);
    if (!applied.ok()) return to_grpc_status(applied.status());
    const ModeOptions options = plan->options;
    const auto bytes = [&] {
      return modes_cached(*session, options)
                 ? 0
                 : mode_solve_bytes(sheet_size(*session->sheet()), options);
    };
    const MemoryClaim claim{"ComputeModes", log.tenant()};
    if (Status s = admission_.budget().fits(bytes(), claim); !s.ok()) return to_grpc_status(s);
    // Held from here until the computation's task ends, waits included.
    auto slot = tenant_computations_.acquire(log.tenant());
    if (!slot.ok()) return to_grpc_status(slot.status());
    const AdmissionWait wait = wait_of(*context);
    auto lease = session->computation_mutex().acquire(wait.give_up);
    if (!lease.ok()) return to_grpc_status(lease.status());
    auto memory = admission_.reserve(bytes(), claim, wait);
    if (!memory.ok()) return to_grpc_status(memory.status());
    using Event = v1::ComputeModesEvent;
    return run_streaming_call<Event>(
        *context, *writer, pool_, computations_, stream_limits(),
        [this, options, limits = *applied,
         admitted = Admitted{session, std::move(*lease), std::move(*slot), std::move(*memory)}](
            StreamSink<Event>& sink) {
          const auto start = std::chrono::steady_clock::now();
          std::optional<ModePhase> last_phase;
          const ModeCallback progress = [&](const ModeProgress& p) {
            if (p.phase == ModePhase::kDone) return sink.keep_going();
            Event event;
            event.set_phase(phase_name(p.phase));
            event.set_iterations(p.iterations);
            // A phase's first event is kept; its iteration updates are coalesced.
            const bool repeat = last_phase == p.phase;
            last_phase = p.phase;
            return sink.emit(std::move(event), repeat ? Delivery::kLatest : Delivery::kEvery);
          };
          auto modes = ensure_modes(sessions_, *admitted.session, options, progress);
          if (!modes.ok()) return modes.status();
          Event result;
          *result.mutable_result() = to_modes_result(*modes->modes, options.count, modes->cached,
                                                     modes->cached ? 0.0 : seconds_since(start));
          set_limits(limits, *result.mutable_result()->mutable_limits());
          result.set_iterations(modes->modes->restarts);
          sink.emit(std::move(result));
          sessions_.touch(*admitted.session);
          return Status{};
        });
  });
}

grpc::Status ModalFoldService::GetMode(grpc::ServerContext* context,
                                       const v1::GetModeRequest* request,
                                       grpc::ServerWriter<v1::ArrayChunk>* writer) {
  return handle("GetMode", context, request->session_id(), [&](RpcLog& log) {
    auto session = find_session(request->session_id(), log.tenant());
    if (!session.ok()) return to_grpc_status(session.status());
    const Sheet& sheet = *(*session)->sheet();
    auto plan = plan_get_mode(*request, (*session)->snapshot().scene(), mode_limit(sheet));
    if (!plan.ok()) return to_grpc_status(plan.status());
    const auto modes = (*session)->modes(plan->mass);
    const int cached = modes ? static_cast<int>(modes->vectors.cols()) : 0;
    if (plan->mode >= cached) {
      return to_grpc_status(failed_precondition(fmt::format(
          "mode: {} not computed ({} cached for mass model {}); call ComputeModes with count >= {}",
          plan->mode, cached, scene::mass_model_name(plan->mass), plan->mode + 1)));
    }
    const Eigen::VectorXd u = modes->vectors.col(plan->mode);
    const Eigen::VectorXd values = plan->strain_space ? strain_space_mode(sheet, u) : u;
    std::int64_t offset = 0;
    const auto watch = watchdog_.watch(*context);
    do {
      if (context->IsCancelled()) return grpc::Status(grpc::StatusCode::CANCELLED, "cancelled");
      if (!write_watched(*watch, *writer,
                         pack_chunk(values, offset, plan->chunk_values, plan->precision))) {
        return grpc::Status(grpc::StatusCode::CANCELLED, "the stream was closed");
      }
      offset += plan->chunk_values;
    } while (offset < values.size());
    return grpc::Status::OK;
  });
}

// ---- extrapolation ----

grpc::Status ModalFoldService::Extrapolate(grpc::ServerContext* context,
                                           const v1::ExtrapolateRequest* request,
                                           grpc::ServerWriter<v1::ExtrapolateEvent>* writer) {
  return handle("Extrapolate", context, request->session_id(), [&](RpcLog& log) {
    auto found = find_session(request->session_id(), log.tenant());
    if (!found.ok()) return to_grpc_status(found.status());
    std::shared_ptr<SessionState> session = *found;
    auto planned = plan_extrapolation(*request, session->snapshot().scene(), *session->sheet());
    if (!planned.ok()) return to_grpc_status(planned.status());
    auto applied = admission_.cap(*planned);
    if (!applied.ok()) return to_grpc_status(applied.status());
    const SheetSize size = sheet_size(*session->sheet());
    const auto bytes = [&] {
      return extrapolation_bytes(size, *planned, modes_cached(*session, planned->mode_options));
    };
    // The stream's buffer is held by this handler until the last event is written, which
    // may be after the computation (and its reservation) ended.
    const std::int64_t buffer_bytes =
        extrapolation_stream_bytes(size, *planned, kStreamPayloadCapacity);
    const MemoryClaim claim{"Extrapolate", log.tenant()};
    if (Status s = admission_.budget().fits(bytes() + buffer_bytes, claim); !s.ok())
      return to_grpc_status(s);
    auto slot = tenant_computations_.acquire(log.tenant());  // held as in ComputeModes
    if (!slot.ok()) return to_grpc_status(slot.status());
    const AdmissionWait wait = wait_of(*context);
    auto lease = session->computation_mutex().acquire(wait.give_up);
    if (!lease.ok()) return to_grpc_status(lease.status());
    auto memory = admission_.reserve_parts({bytes(), buffer_bytes}, claim, wait);
    if (!memory.ok()) return to_grpc_status(memory.status());
    // What contact decides is bounded at runtime: contact is not known before the fold, so a
    // fold needing more than its estimate's share grows its reservation, where the budget and
    // its tenant's share have room at that moment, or stops (memory_budget.h, MemoryGrowth).
    // The growth lives with the plan, so with the computation.
    const std::int64_t allowance = extrapolation_state_allowance(
        size, *planned, modes_cached(*session, planned->mode_options));
    planned->request.newton.memory_limit_bytes = allowance;
    planned->request.newton.memory_grant =
        [growth = std::make_shared<MemoryGrowth>(admission_.budget(), claim),
         allowance](std::int64_t needed) { return growth->grow_to(needed - allowance); };
    using Event = v1::ExtrapolateEvent;
    return run_streaming_call<Event>(
        *context, *writer, pool_, computations_, stream_limits(),
        [this, plan = std::move(planned).value(), limits = *applied,
         admitted = Admitted{session, std::move(*lease), std::move(*slot),
                             std::move((*memory)[0])}](StreamSink<Event>& sink) {
          return run_extrapolation(sessions_, *admitted.session, plan, limits,
                                   admitted.memory->bytes(), sink);
        },
        step_positions_shedding(request->every_position()));
  });
}

// ---- design jobs ----

grpc::Status ModalFoldService::StartDesignJob(grpc::ServerContext* context,
                                              const v1::StartDesignJobRequest* request,
                                              v1::Job* response) {
  return handle("StartDesignJob", context, request->session_id(), [&](RpcLog& log) {
    auto found = find_session(request->session_id(), log.tenant());
    if (!found.ok()) return to_grpc_status(found.status());
    std::shared_ptr<SessionState> session = *found;
    auto planned = plan_design(request->spec(), session->snapshot().scene(), *session->sheet());
    if (!planned.ok()) return to_grpc_status(planned.status());
    auto applied = admission_.cap(*planned);
    if (!applied.ok()) return to_grpc_status(applied.status());
    const std::int64_t bytes = design_bytes(sheet_size(*session->sheet()), *planned,
                                            modes_cached(*session, planned->mode_options));
    if (Status s = admission_.budget().fits(bytes, MemoryClaim{"StartDesignJob", log.tenant()});
        !s.ok()) {
      return to_grpc_status(s);
    }
    v1::DesignSpec spec = request->spec();
    if (applied->threads_clamped()) spec.mutable_solver()->set_threads(applied->threads);
    // The task holds the slot: released when the pool drops it (run, or cancelled queued).
    auto slot = tenant_computations_.acquire(log.tenant());
    if (!slot.ok()) return to_grpc_status(slot.status());
    auto started = jobs_.start(
        session->id(), spec,
        [this, session, bytes, plan = std::move(planned).value(), slot = *slot,
         tenant = log.tenant()](JobContext& job) {
          return run_design_task(sessions_, *session, plan, job, admission_, bytes, tenant);
        },
        log.tenant());
    if (!started.ok()) return to_grpc_status(started.status());
    log.set_id(fmt::format("{} job={}", session->id(), started->id()));
    *response = std::move(started).value();
    set_limits(*applied, *response->mutable_limits());
    return grpc::Status::OK;
  });
}

grpc::Status ModalFoldService::GetJob(grpc::ServerContext* context,
                                      const v1::GetJobRequest* request, v1::Job* response) {
  return handle("GetJob", context, request->job_id(), [&](RpcLog& log) {
    if (Status s = check_id_given("job_id", request->job_id()); !s.ok()) return invalid(s);
    return reply_with(jobs_.get(request->job_id(), log.tenant()), *response);
  });
}

grpc::Status ModalFoldService::ListJobs(grpc::ServerContext* context,
                                        const v1::ListJobsRequest* request,
                                        v1::ListJobsResponse* response) {
  return handle("ListJobs", context, request->session_id(), [&](RpcLog& log) {
    if (Status s = check_page_size("page_size", request->page_size()); !s.ok()) return invalid(s);
    std::string next;
    for (auto& job : jobs_.list(request->session_id(), request->page_size(), request->page_token(),
                                &next, log.tenant())) {
      *response->add_jobs() = std::move(job);
    }
    response->set_next_page_token(next);
    return grpc::Status::OK;
  });
}

grpc::Status ModalFoldService::CancelJob(grpc::ServerContext* context,
                                         const v1::CancelJobRequest* request, v1::Job* response) {
  return handle("CancelJob", context, request->job_id(), [&](RpcLog& log) {
    if (Status s = check_id_given("job_id", request->job_id()); !s.ok()) return invalid(s);
    return reply_with(jobs_.cancel(request->job_id(), log.tenant()), *response);
  });
}

grpc::Status ModalFoldService::DeleteJob(grpc::ServerContext* context,
                                         const v1::DeleteJobRequest* request,
                                         v1::DeleteJobResponse*) {
  return handle("DeleteJob", context, request->job_id(), [&](RpcLog& log) {
    if (Status s = check_id_given("job_id", request->job_id()); !s.ok()) return invalid(s);
    return to_grpc_status(jobs_.remove(request->job_id(), log.tenant()));
  });
}

grpc::Status ModalFoldService::WatchJob(grpc::ServerContext* context,
                                        const v1::WatchJobRequest* request,
                                        grpc::ServerWriter<v1::Job>* writer) {
  return handle("WatchJob", context, request->job_id(), [&](RpcLog& log) {
    if (Status s = check_id_given("job_id", request->job_id()); !s.ok()) return invalid(s);
    std::uint64_t seen = 0;
    const auto watch = watchdog_.watch(*context);
    for (;;) {
      if (context->IsCancelled()) return grpc::Status(grpc::StatusCode::CANCELLED, "cancelled");
      auto change =
          jobs_.wait_for_change(request->job_id(), seen, kWatchPollInterval, log.tenant());
      if (!change.ok()) return to_grpc_status(change.status());
      if (change->version == seen) continue;
      seen = change->version;
      if (!write_watched(*watch, *writer, change->job)) {
        return grpc::Status(grpc::StatusCode::CANCELLED, "the stream was closed");
      }
      if (change->job.done()) return grpc::Status::OK;
    }
  });
}

}  // namespace modalfold::server
