#include "core/design/design_job.h"

#include <algorithm>
#include <chrono>

#include "core/design/design_problem.h"
#include "core/design/design_validation.h"
#include "core/design/lbfgs_minimizer.h"
#include "core/design/rigid_transform.h"
#include "core/model/sheet.h"

namespace modalfold {
namespace {

// Optimiser: L-BFGS as in the supplement, our own (lbfgs_minimizer.h says why not
// liblbfgs). A trial point whose equilibrium fails is reported as "no value" and the line
// search brackets below it.

/// Length of the first step in the optimiser's variables z (below): 0.1 rad of largest
/// fold, 0.1 rad of rotation, 0.1 sheet radii of translation. The design landscape is not
/// convex; a first step of a full radian can jump into another basin. Later steps are sized
/// by the curvature pairs.
constexpr double kFirstStepLength = 0.1;
/// (s, y) pairs kept: the parameter count is small (modes + 6), a handful suffices.
constexpr int kMemory = 6;

using IterationCallback = std::function<bool(const DesignIterationInfo&)>;

/// Largest distance of a reference vertex from the reference centroid [m].
double sheet_radius(const Sheet& sheet) {
  const Eigen::VectorXd& X = sheet.reference_positions();
  const Eigen::Vector3d centroid = vertex_centroid(X);
  double radius = 0.0;
  for (Eigen::Index v = 0; v < X.size() / 3; ++v)
    radius = std::max(radius, (X.segment<3>(3 * v) - centroid).norm());
  return radius;
}

/// The run's state between the optimiser's callbacks.
class DesignRun {
 public:
  DesignRun(const Sheet& sheet, DesignProblem& problem, const DesignOptions& options,
            const IterationCallback& on_iteration)
      : problem_(&problem),
        options_(&options),
        on_iteration_(&on_iteration),
        start_(std::chrono::steady_clock::now()) {
    // z = scale ⊙ p: coefficients in radians of largest fold, rotation in radians,
    // translation in sheet radii, so one unit is a similar change of shape for each.
    const int m = problem.coefficient_count();
    scale_ = Eigen::VectorXd::Ones(problem.parameter_count());
    for (int i = 0; i < m; ++i) {
      if (problem.fold_rate(i) > 0.0) scale_[i] = problem.fold_rate(i);
    }
    if (options.rigid_parameters) scale_.tail<3>().setConstant(1.0 / sheet_radius(sheet));
  }

  Eigen::VectorXd to_z(const Eigen::VectorXd& p) const { return p.cwiseProduct(scale_); }
  Eigen::VectorXd to_p(const Eigen::VectorXd& z) const { return z.cwiseQuotient(scale_); }
  /// dT/dz from dT/dp.
  Eigen::VectorXd gradient_z(const Eigen::VectorXd& gradient_p) const {
    return gradient_p.cwiseQuotient(scale_);
  }
  const Eigen::VectorXd& accepted_gradient() const { return accepted_.gradient; }

  /// The optimiser's objective: T and dT/dz, or nothing when the equilibrium fails.
  std::optional<double> evaluate(const Eigen::VectorXd& z, Eigen::VectorXd& gradient_z) {
    DesignEvaluation evaluation = problem_->evaluate(to_p(z));
    if (!evaluation.solved) return std::nullopt;
    gradient_z = this->gradient_z(evaluation.gradient);
    last_z_ = z;
    last_ = std::move(evaluation);
    return last_.objective;
  }

  /// Records the initial state (iteration 0); false = cancelled.
  bool start(const Eigen::VectorXd& p, DesignEvaluation evaluation) {
    initial_objective_ = evaluation.objective;
    initial_gradient_norm_ = evaluation.gradient.norm();
    return accept(0, p, std::move(evaluation));
  }

  /// The optimiser's progress callback: records iterate k and applies the stopping tests.
  bool on_progress(int k, const Eigen::VectorXd& z) {
    // The accepted point was the last one evaluated unless the line search fell back on an
    // earlier Armijo point; evaluate again then (from the warm start, it is cheap).
    DesignEvaluation evaluation =
        last_z_.size() == z.size() && last_z_ == z ? std::move(last_) : problem_->evaluate(to_p(z));
    if (!evaluation.solved) {  // cannot happen for a point that was evaluated before
      stop_reason_ = "line_search_failed";
      return false;
    }
    if (!accept(k, to_p(z), std::move(evaluation))) return false;
    if (accepted_.objective <= options_->relative_objective_tolerance * initial_objective_) {
      stop_reason_ = "objective_tolerance";
      return false;
    }
    if (accepted_.gradient.norm() <= options_->gradient_tolerance * initial_gradient_norm_) {
      stop_reason_ = "gradient_tolerance";
      return false;
    }
    if (k >= options_->max_iterations) {
      stop_reason_ = "max_iterations";
      return false;
    }
    return true;
  }

  bool cancelled() const { return cancelled_ || problem_->stopped(); }
  int iterations() const { return iterations_; }
  double initial_objective() const { return initial_objective_; }
  double initial_gradient_norm() const { return initial_gradient_norm_; }
  void set_stop_reason(std::string reason) { stop_reason_ = std::move(reason); }

  DesignOutcome outcome() const {
    DesignOutcome out;
    const int m = problem_->coefficient_count();
    out.coefficients = accepted_p_.head(m);
    if (options_->rigid_parameters) out.rigid_parameters = accepted_p_.tail<6>();
    out.positions = accepted_.positions;
    out.objective = accepted_.objective;
    out.initial_objective = initial_objective_;
    out.inside_fraction = accepted_.inside_fraction;
    out.stable = accepted_.stable;
    out.iterations = iterations_;
    out.equilibrium_solves = problem_->equilibrium_solves();
    out.failed_equilibria = problem_->failed_evaluations();
    out.newton_iterations = problem_->newton_iterations();
    out.stop_reason = stop_reason_;
    out.history = history_;
    return out;
  }

 private:
  bool accept(int k, const Eigen::VectorXd& p, DesignEvaluation evaluation) {
    iterations_ = k;
    accepted_p_ = p;
    accepted_ = std::move(evaluation);
    problem_->set_warm_start(accepted_.equilibrium);
    DesignIterationInfo info;
    info.iteration = k;
    info.objective = accepted_.objective;
    info.gradient_norm = accepted_.gradient.norm();
    info.coefficients = p.head(problem_->coefficient_count());
    if (options_->rigid_parameters) info.rigid_parameters = p.tail<6>();
    info.inside_fraction = accepted_.inside_fraction;
    info.elapsed_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    info.equilibrium_solves = problem_->equilibrium_solves();
    history_.push_back(info);
    if (*on_iteration_ && !(*on_iteration_)(history_.back())) {
      cancelled_ = true;
      return false;
    }
    return true;
  }

  DesignProblem* problem_;
  const DesignOptions* options_;
  const IterationCallback* on_iteration_;
  std::chrono::steady_clock::time_point start_;
  Eigen::VectorXd scale_;
  Eigen::VectorXd last_z_;
  DesignEvaluation last_;
  Eigen::VectorXd accepted_p_;
  DesignEvaluation accepted_;
  double initial_objective_ = 0.0;
  double initial_gradient_norm_ = 0.0;
  int iterations_ = 0;
  bool cancelled_ = false;
  std::string stop_reason_;
  std::vector<DesignIterationInfo> history_;
};

}  // namespace

StatusOr<DesignOutcome> run_design(const Sheet& sheet, const LinearModes& modes,
                                   const DesignOptions& options,
                                   const IterationCallback& on_iteration,
                                   const std::function<bool()>& stop_requested) {
  MODALFOLD_RETURN_IF_ERROR(validate_design_options(sheet, modes, options));
  DesignProblem problem(sheet, modes, options);
  problem.set_stop_requested(stop_requested);
  const int m = problem.coefficient_count();
  DesignRun run(sheet, problem, options, on_iteration);

  Eigen::VectorXd p0 = Eigen::VectorXd::Zero(problem.parameter_count());
  if (options.initial_coefficients.size() != 0) p0.head(m) = options.initial_coefficients;
  if (options.initial_rigid_parameters.size() != 0) p0.tail<6>() = options.initial_rigid_parameters;
  DesignEvaluation initial = problem.evaluate(p0);
  if (problem.stopped()) return cancelled("design: cancelled by the caller at iteration 0");
  if (!initial.solved) {
    return numerical_failure(std::string("initial equilibrium: Newton ") +
                             solve_status_name(initial.solve_status) +
                             " at the initial coefficients");
  }
  if (!run.start(p0, std::move(initial)))
    return cancelled("design: cancelled by the caller at iteration 0");
  if (run.initial_objective() == 0.0) {
    run.set_stop_reason("already_satisfied");
    return run.outcome();
  }
  if (run.initial_gradient_norm() == 0.0) {
    run.set_stop_reason("gradient_tolerance");
    return run.outcome();
  }

  LbfgsOptions lbfgs;
  lbfgs.memory = kMemory;
  lbfgs.max_iterations = options.max_iterations;
  lbfgs.first_step_length = kFirstStepLength;
  const Eigen::VectorXd z0 = run.to_z(p0);
  const Eigen::VectorXd g0 = run.gradient_z(run.accepted_gradient());
  const LbfgsResult result = minimize_lbfgs(
      [&](const Eigen::VectorXd& z, Eigen::VectorXd& g) { return run.evaluate(z, g); }, z0,
      run.initial_objective(), g0, lbfgs,
      [&](int k, const Eigen::VectorXd& z, double, const Eigen::VectorXd&) {
        return run.on_progress(k, z);
      });

  if (run.cancelled()) {
    return cancelled("design: cancelled by the caller at iteration " +
                     std::to_string(run.iterations()));
  }
  switch (result.status) {
    case LbfgsStatus::kStopped:
      break;  // on_progress set the reason
    case LbfgsStatus::kMaxIterations:
      run.set_stop_reason("max_iterations");
      break;
    case LbfgsStatus::kZeroGradient:
      run.set_stop_reason("gradient_tolerance");
      break;
    case LbfgsStatus::kLineSearchFailed:
      run.set_stop_reason("line_search_failed");
      break;
  }
  return run.outcome();
}

}  // namespace modalfold
