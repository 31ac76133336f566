/// Self-contact through the real pipeline: sheet → linear modes → strain-space extrapolation.

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "core/contact/distance/triangle_intersection.h"
#include "core/contact/potentials/self_contact_potential.h"
#include "core/folding/extrapolation.h"
#include "core/mesh/mesh_generators.h"
#include "core/model/sheet.h"
#include "core/modes/linear_modes.h"
#include "support/sheets.h"

namespace modalfold {
namespace {

using testing::modes_of;

ExtrapolationRequest request_for(int mode, double degrees, int steps, ContactMode contact) {
  ExtrapolationRequest request = testing::one_mode_fold(mode, degrees, steps);
  request.contact.mode = contact;
  return request;
}

/// The same fold of a sheet with contact off and on kAuto: what kAuto changes.
struct OffAndAuto {
  StatusOr<ExtrapolationResult> off;
  StatusOr<ExtrapolationResult> automatic;
};

OffAndAuto fold_off_and_auto(const Sheet& sheet, int mode, double degrees, int steps) {
  const LinearModes modes = modes_of(sheet, 12);
  return {extrapolate(sheet, modes, request_for(mode, degrees, steps, ContactMode::kOff)),
          extrapolate(sheet, modes, request_for(mode, degrees, steps, ContactMode::kAuto))};
}

TEST(ExtrapolationContact, ModeThirtyTipsMeetWithoutInterpenetratingAndTheShapeSettles) {
  // The paper's Fig. 5 (supplement Sec. 4.1): mode 30 of a square sheet folds two opposite
  // tips onto each other at the centre. Without contact the 20×20 sheet passes through itself
  // near 138° (linearised fold angle); with contact the tips touch there and further
  // actuation changes the shape less and less. 15° per step, to 210°.
  const Sheet sheet = testing::make_sheet(testing::square_mesh(20));
  const LinearModes modes = modes_of(sheet, 32);
  const auto off = extrapolate(sheet, modes, request_for(30, 210.0, 14, ContactMode::kOff));
  ASSERT_TRUE(off.ok());
  bool off_intersects = false;
  for (const auto& s : off->steps)
    off_intersects = off_intersects || mesh_self_intersects(sheet.mesh(), s.positions);
  EXPECT_TRUE(off_intersects) << "the scene must really need contact";

  const auto on = extrapolate(sheet, modes, request_for(30, 210.0, 14, ContactMode::kOn));
  ASSERT_TRUE(on.ok()) << on.status().to_string();
  ASSERT_TRUE(on->completed) << on->failure.to_string();
  int first_contact = -1;
  std::vector<double> change;  // |x_k − x_{k−1}| between successive steps
  for (size_t k = 0; k < on->steps.size(); ++k) {
    const StepRecord& s = on->steps[k];
    EXPECT_TRUE(s.converged);
    EXPECT_FALSE(mesh_self_intersects(sheet.mesh(), s.positions)) << "step " << s.step;
    EXPECT_TRUE(s.contact_active);
    if (first_contact < 0 && s.energy.contact > 0.0) first_contact = static_cast<int>(k);
    if (first_contact >= 0) {
      EXPECT_GT(s.energy.contact, 0.0) << "step " << s.step;  // once touching, stays touching
      EXPECT_GT(s.min_distance, 0.0);
      EXPECT_LT(s.min_distance, 0.1 * sheet.mean_edge_length());  // within d̂
    }
    change.push_back(k == 0 ? 0.0 : (s.positions - on->steps[k - 1].positions).norm());
  }
  ASSERT_GE(first_contact, 4) << "contact should start well into the schedule";
  ASSERT_LE(first_contact, static_cast<int>(on->steps.size()) - 4)
      << "and the schedule go well past it";
  const double before = change[first_contact - 1];
  for (size_t k = first_contact + 1; k < change.size(); ++k) {
    EXPECT_LT(change[k], before) << "step " << k + 1;
    EXPECT_LT(change[k], 1.05 * change[k - 1]) << "step " << k + 1;  // decreasing
  }
  EXPECT_LT(change.back(), 0.5 * before);
}

TEST(ExtrapolationContact, AutoModeIsBitIdenticalToOffWhenNothingComesNear) {
  // Mode 7 rolls the 20×20 sheet into a tube: at 45° (linearised, per hinge) its 20 hinges
  // turn it past a full circle and the kOff result passes through itself from ~22°. At 15°
  // the roll stays open (about 300° of turning, a gap of several centimetres): nothing comes
  // near, and kAuto must cost nothing and change nothing.
  const Sheet sheet = testing::make_sheet(testing::square_mesh(20));
  const auto [off, automatic] = fold_off_and_auto(sheet, 7, 15.0, 6);
  ASSERT_TRUE(off.ok() && automatic.ok());
  ASSERT_TRUE(off->completed && automatic->completed);
  ASSERT_EQ(off->steps.size(), automatic->steps.size());
  EXPECT_EQ(off->total_newton_iterations, automatic->total_newton_iterations);
  SelfContactPotential probe(sheet, ContactOptions{ContactMode::kOn, 0.0});
  for (size_t k = 0; k < off->steps.size(); ++k) {
    probe.update(off->steps[k].positions);
    EXPECT_GT(probe.min_distance(), kActivationBand * probe.activation_distance())
        << "premise: nothing near";
    EXPECT_FALSE(automatic->steps[k].contact_active);
    EXPECT_EQ(automatic->steps[k].energy.contact, 0.0);
    EXPECT_TRUE(automatic->steps[k].positions == off->steps[k].positions) << "step " << k + 1;
    // The step's time in the contact term: none without it; with it, some of the step's time
    // (every step at least updates the term) and never more than all of it.
    EXPECT_EQ(off->steps[k].contact_seconds, 0.0);
    EXPECT_GT(automatic->steps[k].contact_seconds, 0.0) << "step " << k + 1;
    EXPECT_LT(automatic->steps[k].contact_seconds, automatic->steps[k].seconds) << "step " << k + 1;
  }
}

TEST(ExtrapolationContact, SliverCellsAreNotInContactAtRestAndFoldAsWithoutContact) {
  // 200 x 2 cells of 1 mm x 100 mm: columns 1 mm apart, mean edge about 34 mm. A d̂ of a
  // tenth of the mean edge (3.4 mm) put every column inside the barrier of its neighbours'
  // neighbours at rest: kAuto held mode 6 flat (0.00° after five steps to 60°), and the
  // transposed mesh took 0.5 s per Newton iteration. The derived d̂ stays below the
  // sheet's own clearance at rest.
  const auto mesh = rectangle_sheet(0.2, 0.2, 200, 2, TriangulationPattern::kUniform);
  ASSERT_TRUE(mesh.ok());
  const Sheet sheet = testing::make_sheet(*mesh);
  const double clearance = rest_clearance(sheet, sheet.mean_edge_length());
  ASSERT_LT(clearance, 0.05 * sheet.mean_edge_length()) << "premise: slivers";
  SelfContactPotential contact(sheet, ContactOptions{ContactMode::kAuto, 0.0});
  EXPECT_LE(contact.activation_distance(), kRestClearanceFraction * clearance);
  EXPECT_FALSE(contact.update(sheet.reference_positions()));

  const auto [off, automatic] = fold_off_and_auto(sheet, 6, 30.0, 3);
  ASSERT_TRUE(off.ok() && automatic.ok());
  ASSERT_TRUE(off->completed && automatic->completed) << automatic->failure.to_string();
  ASSERT_EQ(off->steps.size(), automatic->steps.size());
  for (size_t k = 0; k < off->steps.size(); ++k) {
    EXPECT_GT(off->steps[k].max_fold_angle_deg, 5.0 * static_cast<double>(k + 1)) << "it folds";
    EXPECT_FALSE(automatic->steps[k].contact_active) << "step " << k + 1;
    EXPECT_TRUE(automatic->steps[k].positions == off->steps[k].positions) << "step " << k + 1;
  }
}

TEST(ExtrapolationContact, AutoModeSwitchesOnAndPreventsTheRollFromPassingThroughItself) {
  const Sheet sheet = testing::make_sheet(testing::square_mesh(12));
  const auto [off, automatic] = fold_off_and_auto(sheet, 7, 45.0, 6);
  ASSERT_TRUE(off.ok() && automatic.ok());
  ASSERT_TRUE(automatic->completed) << automatic->failure.to_string();
  EXPECT_TRUE(mesh_self_intersects(sheet.mesh(), off->steps.back().positions));
  bool switched_on = false;
  for (const auto& s : automatic->steps) {
    EXPECT_FALSE(mesh_self_intersects(sheet.mesh(), s.positions)) << "step " << s.step;
    switched_on = switched_on || s.contact_active;
  }
  EXPECT_TRUE(switched_on);
  EXPECT_FALSE(automatic->steps.front().contact_active);
}

/// The roll above: its first steps come nowhere near, later ones switch contact on; and a
/// memory limit below any factor.
class RollUnderAMemoryLimit : public ::testing::Test {
 protected:
  static constexpr std::int64_t kTinyLimit = 1024;
  void SetUp() override { ASSERT_TRUE(unlimited.ok() && unlimited->completed); }

  const Sheet sheet = testing::make_sheet(testing::square_mesh(12));
  const LinearModes modes = modes_of(sheet, 12);
  ExtrapolationRequest request = request_for(7, 45.0, 6, ContactMode::kAuto);
  const StatusOr<ExtrapolationResult> unlimited = extrapolate(sheet, modes, request);
};

TEST_F(RollUnderAMemoryLimit, AFoldWhoseContactExceedsItsMemoryLimitEndsWithItsStepsSoFar) {
  // The limit leaves the steps before contact alone and ends the fold where contact would
  // merge its entries into the Hessian, before they are allocated.
  request.newton.memory_limit_bytes = kTinyLimit;
  const auto limited = extrapolate(sheet, modes, request);
  ASSERT_TRUE(limited.ok()) << limited.status().to_string();
  EXPECT_FALSE(limited->completed);
  EXPECT_EQ(limited->failure.code(), StatusCode::kResourceExhausted);
  const std::string& message = limited->failure.message();
  EXPECT_NE(message.find("step "), std::string::npos) << message;
  EXPECT_NE(message.find("its factor"), std::string::npos) << message;
  EXPECT_NE(message.find("Hessian entries"), std::string::npos) << message;
  EXPECT_NE(message.find("more than the 1 KiB its memory reservation"), std::string::npos)
      << message;
  // The steps before contact are kept, the same as without a limit.
  ASSERT_FALSE(limited->steps.empty());
  ASSERT_LT(limited->steps.size(), unlimited->steps.size());
  for (size_t k = 0; k < limited->steps.size(); ++k) {
    EXPECT_EQ(limited->steps[k].positions, unlimited->steps[k].positions) << "step " << k + 1;
  }

  // A limit the fold fits changes nothing.
  constexpr std::int64_t kAmpleLimit = std::int64_t{1} << 30;
  request.newton.memory_limit_bytes = kAmpleLimit;
  const auto ample = extrapolate(sheet, modes, request);
  ASSERT_TRUE(ample.ok() && ample->completed) << ample->failure.to_string();
  ASSERT_EQ(ample->steps.size(), unlimited->steps.size());
  EXPECT_EQ(ample->steps.back().positions, unlimited->steps.back().positions);
}

TEST_F(RollUnderAMemoryLimit, AMemoryGrantLetsAFoldPastItsLimitOrEndsItSayingWhy) {
  // A grant beyond the limit (the server grows the computation's reservation): asked for all
  // each solve needs, granted, it changes nothing.
  request.newton.memory_limit_bytes = kTinyLimit;
  std::vector<std::int64_t> asked;
  request.newton.memory_grant = [&asked](std::int64_t needed) {
    asked.push_back(needed);
    return Status{};
  };
  const auto granted = extrapolate(sheet, modes, request);
  ASSERT_TRUE(granted.ok() && granted->completed) << granted->failure.to_string();
  ASSERT_EQ(granted->steps.size(), unlimited->steps.size());
  EXPECT_EQ(granted->steps.back().positions, unlimited->steps.back().positions);
  ASSERT_FALSE(asked.empty());
  for (const std::int64_t needed : asked) EXPECT_GT(needed, kTinyLimit);

  // Refused: the fold ends where it would have passed the limit, with the grant's reason.
  request.newton.memory_grant = [](std::int64_t) {
    return Status(StatusCode::kResourceExhausted, "the budget is full");
  };
  const auto refused = extrapolate(sheet, modes, request);
  ASSERT_TRUE(refused.ok()) << refused.status().to_string();
  EXPECT_FALSE(refused->completed);
  EXPECT_EQ(refused->failure.code(), StatusCode::kResourceExhausted);
  const std::string& message = refused->failure.message();
  EXPECT_NE(message.find("more than the 1 KiB its memory reservation leaves for them, and the "
                         "budget is full"),
            std::string::npos)
      << message;
  EXPECT_LT(refused->steps.size(), unlimited->steps.size());
}

}  // namespace
}  // namespace modalfold
