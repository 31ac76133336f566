#include "core/solve/newton_loop.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace modalfold {
namespace {

/// E(x) = ½ k x² in one unknown, stepped by a damped Newton step x ← (1 − damping) x: each
/// accepted step shrinks the residual by the damping factor, so the iteration count is known.
class Quadratic final : public NewtonProblem {
 public:
  double stiffness = 2.0;
  double keep = 0.5;  ///< the fraction of x a step keeps (0: exact Newton)
  bool stall = false;
  bool diverge = false;
  bool stable = true;
  int settles = 0;

  NewtonMeasures evaluate(const Eigen::VectorXd& x) override {
    const double force = stiffness * x[0];
    return {0.5 * stiffness * x[0] * x[0], std::abs(force), std::abs(force)};
  }
  bool settle() override {
    ++settles;
    return stable;
  }
  NewtonStep step(const Eigen::VectorXd& x, double) override {
    NewtonStep step;
    step.diverged = diverge;
    step.stalled = stall;
    step.accepted = !stall && !diverge;
    step.step_length = 1.0 - keep;
    step.shift = 0.25;
    candidate_ = keep * x;
    return step;
  }
  const Eigen::VectorXd& candidate() const override { return candidate_; }

 private:
  Eigen::VectorXd candidate_;
};

Eigen::VectorXd one(double value) { return Eigen::VectorXd::Constant(1, value); }

TEST(NewtonLoop, ConvergesAfterTheStepsTheResidualNeedsAndSettlesOnce) {
  Quadratic problem;
  std::vector<NewtonIterationInfo> seen;
  // Residual 2, 1, 0.5, 0.25: at most 0.3 after three halvings.
  const SolveResult result =
      run_newton(problem, one(1.0), 0.3, 100, [&](const NewtonIterationInfo& info) {
        seen.push_back(info);
        return true;
      });
  EXPECT_EQ(result.status, SolveStatus::kConverged);
  EXPECT_EQ(result.iterations, 3);
  EXPECT_DOUBLE_EQ(result.positions[0], 0.125);
  EXPECT_DOUBLE_EQ(result.residual, 0.25);
  EXPECT_DOUBLE_EQ(result.energy, 0.5 * 2.0 * 0.125 * 0.125);
  EXPECT_TRUE(result.stable);
  EXPECT_EQ(problem.settles, 1);
  // One report per step and one at convergence, which carries no step.
  ASSERT_EQ(seen.size(), 4u);
  EXPECT_DOUBLE_EQ(seen[0].step_length, 0.5);
  EXPECT_DOUBLE_EQ(seen[0].shift, 0.25);
  EXPECT_EQ(seen[3].iteration, 3);
  EXPECT_DOUBLE_EQ(seen[3].step_length, 0.0);
}

TEST(NewtonLoop, ReportsAnUnstableSolution) {
  Quadratic problem;
  problem.stable = false;
  const SolveResult result = run_newton(problem, one(0.0), 1e-12, 10, {});
  EXPECT_TRUE(result.converged());
  EXPECT_EQ(result.iterations, 0);
  EXPECT_FALSE(result.stable);
}

TEST(NewtonLoop, StopsAtTheIterationLimitWithoutSettling) {
  Quadratic problem;
  const SolveResult result = run_newton(problem, one(1.0), 1e-12, 4, {});
  EXPECT_EQ(result.status, SolveStatus::kMaxIterations);
  EXPECT_EQ(result.iterations, 4);
  EXPECT_DOUBLE_EQ(result.positions[0], 1.0 / 16.0);
  EXPECT_EQ(problem.settles, 0);
}

/// How a solve from x = 1 whose first step stalls or diverges ends.
struct Ending {
  SolveResult result;
  int reports = 0;
};
Ending first_step_fails(bool stall, bool diverge) {
  Quadratic problem;
  problem.stall = stall;
  problem.diverge = diverge;
  Ending ending;
  ending.result = run_newton(problem, one(1.0), 1e-12, 10, [&](const NewtonIterationInfo&) {
    ++ending.reports;
    return true;
  });
  return ending;
}

TEST(NewtonLoop, AStalledStepIsReportedADivergedOneIsNot) {
  const Ending stalled = first_step_fails(true, false);
  EXPECT_EQ(stalled.result.status, SolveStatus::kStalled);
  EXPECT_EQ(stalled.reports, 1);
  EXPECT_DOUBLE_EQ(stalled.result.positions[0], 1.0);
  const Ending diverged = first_step_fails(false, true);
  EXPECT_EQ(diverged.result.status, SolveStatus::kDiverged);
  EXPECT_EQ(diverged.reports, 0);
  EXPECT_DOUBLE_EQ(diverged.result.positions[0], 1.0);
}

TEST(NewtonLoop, ANonFiniteStateDiverges) {
  Quadratic problem;
  const SolveResult result =
      run_newton(problem, one(std::numeric_limits<double>::quiet_NaN()), 1e-12, 10, {});
  EXPECT_EQ(result.status, SolveStatus::kDiverged);
  EXPECT_EQ(result.iterations, 0);
}

TEST(NewtonLoop, TheCallbackCancelsAStepOrTheConvergedState) {
  Quadratic problem;
  int reports = 0;
  const SolveResult mid = run_newton(problem, one(1.0), 1e-12, 10,
                                     [&](const NewtonIterationInfo&) { return ++reports < 2; });
  EXPECT_EQ(mid.status, SolveStatus::kCancelled);
  EXPECT_EQ(mid.iterations, 1);
  // The step reported when cancelled is not taken.
  EXPECT_DOUBLE_EQ(mid.positions[0], 0.5);
  const SolveResult last =
      run_newton(problem, one(0.0), 1e-12, 10, [](const NewtonIterationInfo&) { return false; });
  EXPECT_EQ(last.status, SolveStatus::kCancelled);
  EXPECT_TRUE(last.stable);
}

}  // namespace
}  // namespace modalfold
