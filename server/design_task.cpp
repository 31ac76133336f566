#include "server/design_task.h"

#include <mutex>

#include "core/design/design_job.h"
#include "server/convert.h"
#include "server/session_modes.h"

namespace modalfold::server {

StatusOr<v1::DesignResult> run_design_task(SessionStore& store, SessionState& session,
                                           const DesignPlan& plan, JobContext& job) {
  std::lock_guard lock(session.computation_mutex());
  auto modes = ensure_modes(store, session, plan.mode_options,
                            [&](const ModeProgress&) { return !job.cancelled(); });
  if (!modes.ok()) return modes.status();
  auto outcome = run_design(*session.sheet(), *modes->modes, plan.options,
                            [&](const DesignIterationInfo& info) {
                              job.add_iteration(to_design_iteration(info));
                              return !job.cancelled();
                            },
                            [&] { return job.cancelled(); });
  if (!outcome.ok()) return outcome.status();
  session.touch();
  return to_design_result(*outcome);
}

}  // namespace modalfold::server
