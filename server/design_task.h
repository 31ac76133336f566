#pragma once
/// The body of an inverse-design job: modes on demand, then core's run_design with every
/// iteration reported to the job (and cancellation polled from the job's token).

#include <cstdint>
#include <memory>
#include <string>

#include "core/common/status.h"
#include "modalfold/v1/service.pb.h"
#include "server/admission.h"
#include "server/job_runner.h"
#include "server/request_plans.h"
#include "server/session_state.h"
#include "server/session_store.h"

namespace modalfold::server {

/// Runs on a worker: waits (cancellably) for the session's computation lease, then for
/// `memory_bytes` of the budget (and of `tenant`'s share), and holds both for its whole
/// duration.
StatusOr<v1::DesignResult> run_design_task(SessionStore& store, SessionState& session,
                                           const DesignPlan& plan, JobContext& job,
                                           Admission& admission, std::int64_t memory_bytes,
                                           const std::string& tenant);

}  // namespace modalfold::server
