#include "core/design/design_job.h"

#include <gtest/gtest.h>

#include "core/design/design_objective.h"
#include "core/design/design_problem.h"
#include "core/design/design_validation.h"
#include "core/design/rigid_transform.h"
#include "core/folding/step_metrics.h"
#include "design_fixture.h"
#include "support/finite_difference.h"

namespace modalfold {
namespace {

using testing::design_fixture;

/// Folds the sheet by two modes to a known shape (≈ 50° and 35° of largest fold) and
/// returns the chosen modes and coefficients.
struct KnownFold {
  std::vector<int> modes;
  Eigen::VectorXd coefficients;
  Eigen::VectorXd positions;
};

KnownFold known_fold() {
  const auto& [sheet, modes] = design_fixture();
  KnownFold fold;
  fold.modes = testing::first_flexible_modes(modes, 2);
  DesignOptions options;
  options.modes = fold.modes;
  DesignProblem problem(sheet, modes, options);
  fold.coefficients = Eigen::Vector2d(0.9 / problem.fold_rate(0), 0.6 / problem.fold_rate(1));
  // Centred at the origin: where design places a free sheet's fold (and extrapolation
  // reports its states), whatever triangle the solver holds.
  fold.positions = centred(testing::fold_directly(sheet, modes, fold.modes, fold.coefficients));
  return fold;
}

/// Bounding sphere of y about its centroid, radius grown by `growth` (relative).
SphereObjective bounding_sphere(const Eigen::VectorXd& y, double growth) {
  SphereObjective sphere;
  sphere.center = vertex_centroid(y);
  for (Eigen::Index v = 0; v < y.size() / 3; ++v) {
    sphere.radius = std::max(sphere.radius, (y.segment<3>(3 * v) - sphere.center).norm());
  }
  sphere.radius *= 1.0 + growth;
  return sphere;
}

/// Runs the design and checks what a reachable inside-target must give: the objective
/// falls by 1e-8 or more, every vertex ends inside, and the bookkeeping adds up.
void expect_fits(const Sheet& sheet, const LinearModes& modes, const DesignOptions& options,
                 const std::string& label) {
  int reported = 0;
  const auto outcome = run_design(sheet, modes, options, [&](const DesignIterationInfo& info) {
    EXPECT_EQ(info.iteration, reported);
    ++reported;
    return true;
  });
  ASSERT_TRUE(outcome.ok()) << outcome.status().to_string();
  EXPECT_GT(outcome->initial_objective, 0.0);
  EXPECT_LE(outcome->objective, 1e-8 * outcome->initial_objective) << outcome->stop_reason;
  EXPECT_EQ(outcome->inside_fraction, 1.0);
  EXPECT_EQ(outcome->stop_reason, "objective_tolerance");
  EXPECT_EQ(reported, outcome->iterations + 1);
  EXPECT_EQ(outcome->history.size(), static_cast<size_t>(outcome->iterations + 1));
  EXPECT_GE(outcome->equilibrium_solves, outcome->iterations + 1);
  EXPECT_EQ(outcome->positions.size(), sheet.dof_count());
  EXPECT_TRUE(outcome->stable);
  // The history's objective never increases (every accepted step passed Armijo).
  for (size_t k = 1; k < outcome->history.size(); ++k) {
    EXPECT_LE(outcome->history[k].objective, outcome->history[k - 1].objective);
  }
  std::printf("[ %s ] %d iterations, %d solves, objective %.3e -> %.3e, c = %s\n", label.c_str(),
              outcome->iterations, outcome->equilibrium_solves, outcome->initial_objective,
              outcome->objective,
              ::testing::PrintToString(
                  std::vector<double>(outcome->coefficients.begin(), outcome->coefficients.end()))
                  .c_str());
}

TEST(DesignJob, FindsAFoldThatFitsTheBoundingSphereOfAKnownFold) {
  const auto& [sheet, modes] = design_fixture();
  const KnownFold fold = known_fold();
  for (SpherePenalty penalty : {SpherePenalty::kSmooth, SpherePenalty::kPaper}) {
    DesignOptions options;
    options.modes = fold.modes;
    // 1 % larger than the known fold's bounding sphere: the known answer is strictly inside,
    // and the flat sheet is not (its corners stick out).
    options.sphere = bounding_sphere(fold.positions, 0.01);
    options.sphere->penalty = penalty;
    ASSERT_LT(inside_fraction(options, sheet.reference_positions(), 0.0), 1.0);
    expect_fits(sheet, modes, options,
                penalty == SpherePenalty::kSmooth ? "sphere" : "sphere, paper form");
  }
}

TEST(DesignJob, FindsAFoldThatFitsTheBoundingBoxOfAKnownFold) {
  const auto& [sheet, modes] = design_fixture();
  const KnownFold fold = known_fold();
  const Eigen::MatrixXd vertices = fold.positions.reshaped(3, sheet.vertex_count());
  const Eigen::Vector3d low = vertices.rowwise().minCoeff(), high = vertices.rowwise().maxCoeff();
  const Eigen::Vector3d pad = 0.01 * (high - low);
  DesignOptions options;
  options.modes = fold.modes;
  options.box = BoxObjective{low - pad, high + pad};
  ASSERT_LT(inside_fraction(options, sheet.reference_positions(), 0.0), 1.0);
  // From the flat sheet the gradient is exactly zero: bending moves vertices normal to the
  // sheet to first order, and the flat sheet sticks out of this box only in-plane.
  const auto stationary = run_design(sheet, modes, options);
  ASSERT_TRUE(stationary.ok()) << stationary.status().to_string();
  EXPECT_EQ(stationary->stop_reason, "gradient_tolerance");
  EXPECT_EQ(stationary->iterations, 0);
  // So start from a fold: half the known one. (The objective is not convex: from 10 % or
  // 25 % of the known fold L-BFGS settles in local minima with mode 0 folded the other way
  // and 90–98 % of the vertices inside.)
  options.initial_coefficients = 0.5 * fold.coefficients;
  expect_fits(sheet, modes, options, "box");
}

TEST(DesignJob, RecoversAKnownFoldAndPlacementFromATargetMesh) {
  const auto& [sheet, modes] = design_fixture();
  const KnownFold fold = known_fold();
  RigidParameters r;
  r << 0.25, -0.15, 0.3, 0.02, -0.01, 0.03;
  DesignOptions options;
  options.modes = fold.modes;
  options.rigid_parameters = true;
  options.target_mesh = TargetMeshObjective{apply_rigid_transform(fold.positions, r)};
  // From half the known coefficients: the fold of -c, placed by a rotation, is a nearby
  // local fit too, and from c = 0 the first gradient may head for either.
  options.initial_coefficients = 0.5 * fold.coefficients;
  options.max_iterations = 200;
  const auto outcome = run_design(sheet, modes, options);
  ASSERT_TRUE(outcome.ok()) << outcome.status().to_string();
  EXPECT_LE(outcome->objective, 1e-8 * outcome->initial_objective) << outcome->stop_reason;
  EXPECT_EQ(outcome->inside_fraction, 1.0);
  EXPECT_LT((outcome->coefficients - fold.coefficients).norm(), 1e-3 * fold.coefficients.norm());
  EXPECT_LT((outcome->rigid_parameters - r).norm(), 1e-3 * r.norm());
  std::printf("[ target design ] %d iterations, %d solves, stop %s\n", outcome->iterations,
              outcome->equilibrium_solves, outcome->stop_reason.c_str());
}

TEST(DesignJob, FitsASphereElsewhereByMovingTheSheet) {
  // The paper's full parameter set p = [c, r]: the sphere sits off the sheet (the known fold,
  // rotated and moved), so the fold alone cannot fit; the placement must do its part.
  const auto& [sheet, modes] = design_fixture();
  const KnownFold fold = known_fold();
  RigidParameters r;
  r << 0.3, 0.2, -0.1, 0.05, -0.03, 0.08;
  DesignOptions options;
  options.modes = fold.modes;
  options.rigid_parameters = true;
  options.sphere = bounding_sphere(apply_rigid_transform(fold.positions, r), 0.01);
  expect_fits(sheet, modes, options, "sphere + rigid");
}

TEST(DesignJob, SurvivesTrialPointsWhoseEquilibriumFails) {
  // With Newton limited to 20 iterations, long trial steps fail to converge (warm-started
  // solves near the flat sheet need many); the line search must back off from them and the
  // design still succeed.
  const auto& [sheet, modes] = design_fixture();
  DesignOptions options;
  options.modes = testing::first_flexible_modes(modes, 2);
  options.sphere = bounding_sphere(known_fold().positions, 0.01);
  options.newton.max_iterations = 20;
  options.max_iterations = 200;
  const auto outcome = run_design(sheet, modes, options);
  ASSERT_TRUE(outcome.ok()) << outcome.status().to_string();
  EXPECT_GT(outcome->failed_equilibria, 0);
  EXPECT_EQ(outcome->inside_fraction, 1.0) << outcome->stop_reason;
  EXPECT_LE(outcome->objective, 1e-8 * outcome->initial_objective);
  std::printf("[ newton limited ] %d iterations, %d solves, %d failed\n", outcome->iterations,
              outcome->equilibrium_solves, outcome->failed_equilibria);

  // A start whose equilibrium fails is an error, not an outcome.
  options.initial_coefficients = 3.0 * known_fold().coefficients;
  options.newton.max_iterations = 2;
  const auto failed = run_design(sheet, modes, options);
  ASSERT_FALSE(failed.ok());
  EXPECT_EQ(failed.status().code(), StatusCode::kNumericalFailure);
  EXPECT_NE(failed.status().message().find("initial equilibrium"), std::string::npos)
      << failed.status().message();
}

TEST(DesignJob, AlreadySatisfiedAndIterationLimit) {
  const auto& [sheet, modes] = design_fixture();
  DesignOptions options;
  options.modes = testing::first_flexible_modes(modes, 2);
  options.sphere = SphereObjective{vertex_centroid(sheet.reference_positions()), 1.0};
  const auto satisfied = run_design(sheet, modes, options);
  ASSERT_TRUE(satisfied.ok()) << satisfied.status().to_string();
  EXPECT_EQ(satisfied->stop_reason, "already_satisfied");
  EXPECT_EQ(satisfied->iterations, 0);
  EXPECT_EQ(satisfied->objective, 0.0);
  EXPECT_EQ(satisfied->inside_fraction, 1.0);

  options.sphere = bounding_sphere(known_fold().positions, 0.01);
  options.max_iterations = 2;
  const auto limited = run_design(sheet, modes, options);
  ASSERT_TRUE(limited.ok()) << limited.status().to_string();
  EXPECT_EQ(limited->stop_reason, "max_iterations");
  EXPECT_EQ(limited->iterations, 2);
  EXPECT_LT(limited->objective, limited->initial_objective);
}

TEST(DesignJob, CancellationStopsWithinOneIteration) {
  const auto& [sheet, modes] = design_fixture();
  DesignOptions options;
  options.modes = testing::first_flexible_modes(modes, 2);
  options.sphere = bounding_sphere(known_fold().positions, 0.01);
  for (int cancel_at : {0, 2}) {
    int calls = 0;
    int solves_at_cancel = 0;
    const auto outcome = run_design(sheet, modes, options, [&](const DesignIterationInfo& info) {
      ++calls;
      solves_at_cancel = info.equilibrium_solves;
      return info.iteration < cancel_at;
    });
    ASSERT_FALSE(outcome.ok());
    EXPECT_EQ(outcome.status().code(), StatusCode::kCancelled) << outcome.status().to_string();
    EXPECT_EQ(calls, cancel_at + 1);
    EXPECT_GT(solves_at_cancel, 0);
  }
}

TEST(DesignJob, StopRequestedStopsWithinOneNewtonIteration) {
  // A design iteration runs several equilibrium solves (its line search's trials), each of
  // many Newton iterations: a stop requested in the middle of one must not wait for the
  // iteration's end (a job on a large sheet would run on for minutes after CancelJob).
  const auto& [sheet, modes] = design_fixture();
  DesignOptions options;
  options.modes = testing::first_flexible_modes(modes, 2);
  options.sphere = bounding_sphere(known_fold().positions, 0.01);
  int polls = 0;
  const auto complete = run_design(sheet, modes, options, {}, [&] {
    ++polls;
    return false;
  });
  ASSERT_TRUE(complete.ok()) << complete.status().to_string();
  ASSERT_GT(complete->iterations, 2);
  // Polled at least once per Newton iteration of every solve.
  EXPECT_GE(polls, complete->newton_iterations);
  for (const int stop_at : {3, polls / 2}) {
    int asked = 0;
    int reported = 0;
    const auto stopped = run_design(
        sheet, modes, options,
        [&](const DesignIterationInfo&) {
          ++reported;
          return true;
        },
        [&] { return ++asked >= stop_at; });
    ASSERT_FALSE(stopped.ok()) << "stop at poll " << stop_at;
    EXPECT_EQ(stopped.status().code(), StatusCode::kCancelled) << stopped.status().to_string();
    // Nothing ran on after the stop: no further poll, Newton iteration or design iteration.
    EXPECT_EQ(asked, stop_at);
    EXPECT_LT(reported, complete->iterations + 1);
  }
}

struct BadCase {
  std::string name;
  std::function<void(DesignOptions&)> edit;
  std::string message;  ///< must appear in the error
};

TEST(DesignJob, RejectsBadRequestsNamingTheField) {
  const auto& [sheet, modes] = design_fixture();
  const int n3 = sheet.dof_count();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<BadCase> cases = {
      {"no objective", [](DesignOptions& o) { o.sphere.reset(); }, "objective: set at least one"},
      {"zero radius", [](DesignOptions& o) { o.sphere->radius = 0.0; },
       "sphere.radius: must be > 0 [m], got 0"},
      {"negative radius", [](DesignOptions& o) { o.sphere->radius = -1.0; }, "sphere.radius"},
      {"nan radius", [&](DesignOptions& o) { o.sphere->radius = nan; }, "sphere.radius"},
      {"nan centre", [&](DesignOptions& o) { o.sphere->center.y() = nan; },
       "sphere.center: must be finite"},
      {"margin", [](DesignOptions& o) { o.sphere->margin = 1.0; },
       "sphere.margin: must be in [0, 1), got 1"},
      {"bad weight", [](DesignOptions& o) { o.sphere->weight = 0.0; }, "sphere.weight"},
      {"box min >= max",
       [](DesignOptions& o) {
         o.box = BoxObjective{Eigen::Vector3d(0, 0, 0.1), Eigen::Vector3d(1, 1, 0.1)};
       },
       "box.max[2]: must exceed box.min[2] = 0.1, got 0.1"},
      {"box nan",
       [&](DesignOptions& o) {
         o.box = BoxObjective{Eigen::Vector3d(nan, 0, 0), Eigen::Vector3d::Ones()};
       },
       "box: min and max must be finite"},
      {"target size",
       [](DesignOptions& o) { o.target_mesh = TargetMeshObjective{Eigen::VectorXd::Zero(5)}; },
       "target_mesh.vertices: must have " + std::to_string(n3) +
           " numbers (3 per session vertex), got 5"},
      {"target nan",
       [&](DesignOptions& o) {
         o.target_mesh = TargetMeshObjective{Eigen::VectorXd::Zero(n3)};
         o.target_mesh->positions[7] = nan;
       },
       "target_mesh.vertices[7]: must be finite, got nan"},
      {"no modes", [](DesignOptions& o) { o.modes.clear(); }, "modes: must list at least one mode"},
      {"mode out of range",
       [](DesignOptions& o) {
         o.modes = {6, 99};
       },
       "modes[1]: 99 out of range (12 modes computed)"},
      {"negative mode", [](DesignOptions& o) { o.modes = {-1}; }, "modes[0]: -1 out of range"},
      {"rigid mode", [](DesignOptions& o) { o.modes = {2}; }, "modes[0]: 2 is a rigid mode"},
      {"repeated mode",
       [](DesignOptions& o) {
         o.modes = {6, 6};
       },
       "modes[1]: mode 6 repeats modes[0]"},
      {"coefficient size",
       [](DesignOptions& o) { o.initial_coefficients = Eigen::VectorXd::Zero(3); },
       "initial_coefficients: must be empty or have one value per mode (2), got 3"},
      {"coefficient nan",
       [&](DesignOptions& o) { o.initial_coefficients = Eigen::Vector2d(0.0, nan); },
       "initial_coefficients[1]: not finite"},
      {"sphere radius out of scale", [](DesignOptions& o) { o.sphere->radius = 1e-300; },
       "sphere.radius: 1e-300 m is out of scale with the sheet"},
      {"sphere centre out of scale",
       [](DesignOptions& o) { o.sphere->center = Eigen::Vector3d(1e300, 0.0, 0.0); },
       "sphere.center: (1e+300, 0, 0) is 1e+300 m from the sheet"},
      {"box side out of scale",
       [](DesignOptions& o) {
         o.box = BoxObjective{Eigen::Vector3d::Zero(), Eigen::Vector3d(1e-60, 1.0, 1.0)};
       },
       "box: its smallest side: 1e-60 m is out of scale"},
      {"coefficient beyond a full turn",
       [](DesignOptions& o) { o.initial_coefficients = Eigen::Vector2d(1e300, 0.0); },
       "initial_coefficients: a linearised fold angle of"},
      {"rigid size",
       [](DesignOptions& o) {
         o.rigid_parameters = true;
         o.initial_rigid_parameters = Eigen::VectorXd::Zero(4);
       },
       "initial_rigid_parameters: size 4, expected 6"},
      {"max iterations", [](DesignOptions& o) { o.max_iterations = 0; },
       "max_iterations: must be >= 1, got 0"},
      {"tolerance", [](DesignOptions& o) { o.relative_objective_tolerance = -1.0; },
       "relative_objective_tolerance"},
  };
  for (const BadCase& c : cases) {
    DesignOptions options;
    options.modes = {6, 7};
    options.sphere = SphereObjective{Eigen::Vector3d::Zero(), 0.1};
    c.edit(options);
    const auto outcome = run_design(sheet, modes, options);
    ASSERT_FALSE(outcome.ok()) << c.name;
    EXPECT_EQ(outcome.status().code(), StatusCode::kInvalidArgument) << c.name;
    EXPECT_NE(outcome.status().message().find(c.message), std::string::npos)
        << c.name << ": " << outcome.status().message();
  }
}

TEST(DesignJob, TheRequestsOwnRulesNeedNoModesAndNameTheirFieldAfterThePrefix) {
  const auto& [sheet, modes] = design_fixture();
  DesignOptions options;
  options.modes = {6, 7};
  options.sphere = SphereObjective{Eigen::Vector3d::Zero(), 0.1};
  EXPECT_TRUE(validate_design_request(sheet, options, "spec.").ok());
  // The service's path names the spec; the job's, unprefixed, the same rule.
  options.modes = {6, 6};
  EXPECT_EQ(validate_design_request(sheet, options, "spec.").message(),
            "spec.modes[1]: mode 6 repeats modes[0]");
  EXPECT_EQ(run_design(sheet, modes, options).status().message(),
            "modes[1]: mode 6 repeats modes[0]");
  options.modes = {6, 7};
  options.sphere->radius = 0.0;
  EXPECT_EQ(validate_design_request(sheet, options, "spec.").message(),
            "spec.objective.sphere.radius: must be > 0 [m], got 0");
  // Indices beyond the computed modes are the job's to refuse: the request alone is fine.
  options.sphere->radius = 0.1;
  options.modes = {6, 99};
  EXPECT_TRUE(validate_design_request(sheet, options).ok());
  EXPECT_EQ(run_design(sheet, modes, options).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace modalfold
