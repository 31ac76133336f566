/// A failed solve and the continuation's return to its last accepted state: the failed path
/// may have stiffened the contact barrier (κ doubles while the closest pair keeps closing),
/// and the return restores the accepted state's stiffness, so that the state is still an
/// equilibrium of the problem the next solve starts from.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/folding/extrapolation.h"
#include "core/model/sheet.h"
#include "core/modes/linear_modes.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

/// An 8×8 square of 0.2 m (the default material) folded along mode 6 to a linearised 300° in
/// 4 fixed steps, d̂ at 0.49 of the mean edge (the most a scene may ask): step 3's solve runs
/// out of iterations with layers pressing together. Measured before the return restored the
/// stiffness: the solve back at step 2's state started at residual 1167 and 0.474 J against
/// the state's 0.211 J, and went 16 iterations off to another state.
constexpr int kPressedFoldCells = 8;
constexpr double kPressedFoldDegrees = 300;
constexpr int kPressedFoldSteps = 4;
constexpr double kPressedFoldEdgeFraction = 0.49;
/// The energies of one state evaluated twice: summation order only.
constexpr double kSameStateEnergy = 1e-10;

TEST(FailedSubStep, TheReturnToTheLastAcceptedStateIsAnEquilibriumOfTheNextProblem) {
  SheetSpec spec;
  spec.mesh = testing::square_mesh(kPressedFoldCells);
  auto sheet = Sheet::create(std::move(spec));
  ASSERT_TRUE(sheet.ok()) << sheet.status().to_string();
  auto modes = compute_linear_modes(*sheet, ModeOptions{});
  ASSERT_TRUE(modes.ok()) << modes.status().to_string();

  ExtrapolationRequest request;
  request.modes = {{6, 1.0}};
  request.max_linearised_fold_angle_deg = kPressedFoldDegrees;
  request.steps = kPressedFoldSteps;
  request.adaptive = false;
  request.keep_positions = false;
  request.contact.mode = ContactMode::kAuto;
  request.contact.activation_distance = kPressedFoldEdgeFraction * sheet->mean_edge_length();
  std::vector<NewtonIterationInfo> iterations;
  ExtrapolationCallbacks callbacks;
  callbacks.on_iteration = [&](const NewtonIterationInfo& info) {
    iterations.push_back(info);
    return true;
  };
  const auto result = extrapolate(*sheet, *modes, request, callbacks);
  ASSERT_TRUE(result.ok()) << result.status().to_string();

  // The fold stops at step 3 with a clear failure; the steps before are stable equilibria.
  EXPECT_FALSE(result->completed);
  EXPECT_EQ(result->failure.code(), StatusCode::kNumericalFailure);
  EXPECT_NE(result->failure.message().find("step 3"), std::string::npos)
      << result->failure.message();
  ASSERT_EQ(result->steps.size(), 2u);
  for (const StepRecord& s : result->steps) {
    EXPECT_TRUE(s.converged && s.stable) << "step " << s.step;
    EXPECT_TRUE(std::isfinite(s.energy.total())) << "step " << s.step;
    EXPECT_LE(s.newton_iterations, request.newton.max_iterations) << "step " << s.step;
  }
  EXPECT_TRUE(result->steps.back().contact_active);

  // The failed solve ran to the iteration limit; the solve after it, back at step 2's state,
  // converged at its first evaluation, at that state's energy.
  ASSERT_GE(iterations.size(), 2u);
  const NewtonIterationInfo& failed_last = iterations[iterations.size() - 2];
  const NewtonIterationInfo& back = iterations.back();
  EXPECT_EQ(failed_last.iteration, request.newton.max_iterations - 1);
  EXPECT_EQ(back.iteration, 0);
  EXPECT_LE(back.residual, request.newton.tolerance);
  const double accepted = result->steps.back().energy.total();
  EXPECT_NEAR(back.energy, accepted, kSameStateEnergy * accepted);
}

}  // namespace
}  // namespace modalfold
