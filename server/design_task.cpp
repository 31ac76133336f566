#include "server/design_task.h"

#include <mutex>

#include "core/design/design_job.h"
#include "server/convert.h"
#include "server/session_modes.h"

namespace modalfold::server {

StatusOr<v1::DesignResult> run_design_task(SessionStore& store, SessionState& session,
                                           const DesignPlan& plan, JobContext& job,
                                           Admission& admission, std::int64_t memory_bytes,
                                           const std::string& tenant) {
  const auto give_up = [&job] { return job.cancelled(); };
  auto lease = session.computation_mutex().acquire(give_up);
  if (!lease.ok()) return lease.status();
  auto memory = admission.reserve(
      memory_bytes, MemoryClaim{"StartDesignJob", tenant},
      AdmissionWait{std::chrono::steady_clock::now() + kMaxAdmissionWait, give_up});
  if (!memory.ok()) return memory.status();
  auto modes = ensure_modes(store, session, plan.mode_options,
                            [&](const ModeProgress&) { return !job.cancelled(); });
  if (!modes.ok()) return modes.status();
  auto outcome = run_design(
      *session.sheet(), *modes->modes, plan.options,
      [&](const DesignIterationInfo& info) {
        job.add_iteration(to_design_iteration(info));
        return !job.cancelled();
      },
      [&] { return job.cancelled(); });
  if (!outcome.ok()) return outcome.status();
  store.touch(session);
  return to_design_result(*outcome);
}

}  // namespace modalfold::server
