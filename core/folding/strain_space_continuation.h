#pragma once
/// The strain-space method of extrapolate() (docs/model.md#extrapolation): continuation in the
/// coefficient c along rest(c) = rest0 + c d, each sub-step predicted along the tangent
/// dx/dc, solved by Newton, halved where the solve fails and grown after easy ones; saddles
/// left for a lower minimum and snap-throughs followed when the request asks.

#include <Eigen/Core>
#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "core/folding/extrapolation_schedule.h"
#include "core/solve/static_solver.h"
#include "core/solve/timed_extra_potential.h"

namespace modalfold {

class CoarseStart;

/// Solves at rest from x0, leaving a saddle for a lower minimum when the request asks;
/// `escaped` says whether it did, `iterations` grows by every Newton iteration spent.
SolveResult solve_with_escape(StaticSolver& solver, const Sheet& sheet, const Eigen::VectorXd& x0,
                              const Eigen::VectorXd& rest, const ExtrapolationRequest& request,
                              const NewtonCallback& callback, bool& escaped, int& iterations,
                              int max_iterations = 0);

/// Whether a solve's end stops the whole computation (cancelled, or over its memory limit)
/// rather than only the sub-step.
bool ends_computation(SolveStatus status);

class StrainSpaceContinuation {
 public:
  /// The solver and the contact term for the context's sheet and request; no solve yet.
  explicit StrainSpaceContinuation(const ScheduleContext& context);
  ~StrainSpaceContinuation();

  /// The whole schedule: the reference state, then every step.
  StatusOr<ExtrapolationResult> run();

  /// Solves the reference state (which factors H(X) for the first predictor); the failure,
  /// recorded in the result, when it does not converge.
  StatusOr<bool> start();

  /// Continues from (c, x) to `target` by sub-steps; false on failure (failure() says why; c
  /// and x stay at the last converged sub-step), cancellation (was_cancelled()) or a solve
  /// over its memory limit (memory_exceeded()). `solved` is the last converged solve;
  /// `escaped_any` is set when a sub-step left a saddle.
  bool advance_to(double target, StepRecord& record, SolveResult& solved, bool& escaped_any);

  /// Places step k at its measured-angle aim (a max_fold_angle_deg schedule), from the last
  /// accepted angle; `angle` becomes the step's.
  Status place_by_angle(int k, StepRecord& record, SolveResult& solved, bool& escaped_any,
                        double& angle);

  /// An accepted state of the continuation, to return to.
  struct AcceptedState {
    double c = 0.0;
    Eigen::VectorXd x;
    PotentialAdaptation adaptation;
    double sub_step = 0.0;
  };
  AcceptedState accepted_state() const { return {c_, x_, adaptation_, sub_step_}; }
  /// Back at an earlier accepted state, its factorization refreshed for the next predictor;
  /// false when that re-solve stops the computation.
  bool return_to(const AcceptedState& state);

  double coefficient() const { return c_; }
  const Eigen::VectorXd& positions() const { return x_; }
  const std::string& failure() const { return failure_; }
  bool was_cancelled() const { return was_cancelled_; }
  bool memory_exceeded() const { return memory_exceeded_; }

 private:
  /// The start of the sub-step to `next`: x moved along the tangent (when asked; from a flat
  /// reference state only when tangent_predictor_off_flat), shortened to what contact allows.
  Eigen::VectorXd predicted_start(double next);
  /// Records a solve's end that stops the computation (ends_computation) and says whether
  /// it does.
  bool stops(SolveStatus status);
  /// kResourceExhausted: `where` the solver ran out of its memory limit, and why.
  Status memory_failure(const std::string& where) const;
  /// Re-solves at the last accepted (c, x), whose factorization the next predictor needs,
  /// with the contact term's adaptation back at that state's.
  SolveResult refresh();
  /// Solves the sub-step to `next`: from the coarse start where there is one, and from the
  /// continuation's own start (predicted_start) where there is none or the solve from it
  /// does not converge. False when the computation stops.
  bool solve_sub_step(double next, const Eigen::VectorXd& rest, StepRecord& record,
                      SolveResult& solved, bool& escaped);
  /// The contact term's adaptation now (none without contact).
  PotentialAdaptation contact_adaptation() const;
  /// Fills the step's record at the accepted state and emits it; false when cancelled.
  bool finish_step(StepRecord& record, const SolveResult& solved, bool escaped_any,
                   std::chrono::steady_clock::time_point start, double contact_start);

  const ScheduleContext& context_;
  const Sheet& sheet_;
  const ExtrapolationRequest& request_;
  const Eigen::VectorXd& rest0_;
  const Eigen::VectorXd& direction_;
  StaticSolver solver_;
  std::unique_ptr<ExtraPotential> contact_term_;
  std::optional<TimedExtraPotential> timed_contact_;
  ExtraPotential* contact_ = nullptr;
  SolveResult state_;               ///< the reference state's solve
  Eigen::VectorXd x_;               ///< the last accepted state
  double c_ = 0.0;                  ///< and its coefficient
  PotentialAdaptation adaptation_;  ///< and the contact term's adaptation there
  bool reference_flat_ = false;     ///< every hinge of the reference state is flat
  double sub_step_;
  double min_step_;
  std::string failure_;
  bool was_cancelled_ = false;
  bool memory_exceeded_ = false;
  int snaps_ = 0;                        ///< snap-throughs so far, to tell whether a trial snapped
  std::unique_ptr<CoarseStart> coarse_;  ///< none where the sheet or request allows none
};

}  // namespace modalfold
