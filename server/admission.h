#pragma once
/// Admission control: what the server lets a computation ask for, decided before anything
/// is allocated. Server caps override the client (--max-threads-per-job clamps, and the
/// response says so; --max-modes, --max-steps, --max-newton-iterations and
/// --max-design-iterations refuse with RESOURCE_EXHAUSTED naming the flag; a mesh over
/// --max-faces is INVALID_ARGUMENT, as one over --max-vertices);
/// then the request's memory estimate (memory_estimate.h) is reserved against the server's
/// budget (memory_budget.h): refused at once if it can never fit, else waiting, cancellably
/// and no longer than the caller's deadline or kMaxAdmissionWait, for the computations in
/// flight to make room.

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/status.h"
#include "modalfold/v1/scene.pb.h"
#include "server/admission_limits.h"
#include "server/memory_budget.h"
#include "server/memory_estimate.h"
#include "server/request_plans.h"

namespace modalfold::server {

/// How long a request waits for memory at most, whatever its deadline: a queue the budget
/// cannot serve within this is better told to retry than left hanging.
inline constexpr std::chrono::seconds kMaxAdmissionWait{30};

/// What the caps changed in a request (the response reports it).
struct AppliedLimits {
  int threads_requested = 1;
  int threads = 1;
  bool threads_clamped() const { return threads < threads_requested; }
};

/// How a caller waits: until `until`, and not once `give_up()` holds (client cancelled).
struct AdmissionWait {
  std::chrono::steady_clock::time_point until;
  std::function<bool()> give_up;
};

class Admission {
 public:
  Admission(AdmissionLimits limits, MemoryBudget& budget);

  const AdmissionLimits& limits() const { return limits_; }
  MemoryBudget& budget() { return budget_; }

  /// Caps applied to a plan in place: threads clamped, counts over a cap refused.
  StatusOr<AppliedLimits> cap(ModesPlan& plan) const;
  StatusOr<AppliedLimits> cap(ExtrapolationPlan& plan) const;
  StatusOr<AppliedLimits> cap(DesignPlan& plan) const;
  /// CreateSession, before the mesh is built: the face cap, and the Sheet's estimate
  /// against the whole budget. Meshes read from files are counted once read (max_vertices).
  Status check_scene(const v1::Scene& scene) const;
  /// The memory of CreateSession's build (the session's estimate), while it builds, counted
  /// against `tenant`'s share.
  StatusOr<MemoryReservationPtr> reserve_session(const v1::Scene& scene, const std::string& tenant,
                                                 const AdmissionWait& wait);

  /// Reserves `bytes` for `claim` (see MemoryBudget::reserve).
  StatusOr<MemoryReservationPtr> reserve(std::int64_t bytes, const MemoryClaim& claim,
                                         const AdmissionWait& wait);
  /// Reserves the parts of one claim together (see MemoryBudget::reserve_parts).
  StatusOr<std::vector<MemoryReservationPtr>> reserve_parts(const std::vector<std::int64_t>& parts,
                                                            const MemoryClaim& claim,
                                                            const AdmissionWait& wait);

 private:
  int clamp_threads(int requested) const;
  /// The modes a fold or design computes, to reach the highest index asked for (`field`).
  Status cap_mode_count(std::string_view field, int count) const;
  /// The Newton solves of a fold or design (`field`: their iterations), then the threads of
  /// them and of the mode computation; the Newton threads are what the reply reports.
  StatusOr<AppliedLimits> cap_newton(std::string_view field, NewtonOptions& newton,
                                     ModeOptions& mode_options) const;

  AdmissionLimits limits_;
  MemoryBudget& budget_;
};

}  // namespace modalfold::server
