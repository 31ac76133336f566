/// retry_sub_step: a failed sub-step is halved, but one whose solve ran out of iterations
/// goes to the snap size at once (where a snap is taken), never below the smallest step.

#include "core/folding/sub_step_retry.h"

#include <gtest/gtest.h>

namespace modalfold {
namespace {

ExtrapolationRequest with_snap_fraction(double fraction) {
  ExtrapolationRequest request;
  request.snap_step_fraction = fraction;
  return request;
}

TEST(SubStepRetry, ASolveOutOfIterationsGoesToTheSnapFractionAtOnce) {
  const ExtrapolationRequest request = with_snap_fraction(0.125);
  EXPECT_DOUBLE_EQ(retry_sub_step(1.0, 1.0, 1e-3, SolveStatus::kMaxIterations, request), 0.125);
  EXPECT_DOUBLE_EQ(retry_sub_step(0.25, 1.0, 1e-3, SolveStatus::kMaxIterations, request), 0.125);
  // Unfolding (negative steps) keeps its sign.
  EXPECT_DOUBLE_EQ(retry_sub_step(-2.0, -2.0, 1e-3, SolveStatus::kMaxIterations, request), -0.25);
  // At or below the snap fraction already: halved (a snap was taken there, or the step is
  // the last resort before the smallest).
  EXPECT_DOUBLE_EQ(retry_sub_step(0.2, 1.0, 1e-3, SolveStatus::kMaxIterations, request), 0.1);
  EXPECT_DOUBLE_EQ(retry_sub_step(0.125, 1.0, 1e-3, SolveStatus::kMaxIterations, request), 0.0625);
}

TEST(SubStepRetry, OtherFailuresAndNoSnapThroughAreHalved) {
  ExtrapolationRequest request = with_snap_fraction(0.125);
  for (const SolveStatus failed : {SolveStatus::kStalled, SolveStatus::kDiverged}) {
    EXPECT_DOUBLE_EQ(retry_sub_step(1.0, 1.0, 1e-3, failed, request), 0.5);
  }
  request.snap_through = false;
  EXPECT_DOUBLE_EQ(retry_sub_step(1.0, 1.0, 1e-3, SolveStatus::kMaxIterations, request), 0.5);
}

TEST(SubStepRetry, NeverBelowTheSmallestStep) {
  const ExtrapolationRequest request = with_snap_fraction(0.01);
  EXPECT_DOUBLE_EQ(retry_sub_step(1.0, 1.0, 0.1, SolveStatus::kMaxIterations, request), 0.1);
}

TEST(SubStepRetry, TheSnapSizeIsTheSmallestStepWhereThatIsAboveTheSnapFraction) {
  const ExtrapolationRequest request = with_snap_fraction(0.125);
  EXPECT_DOUBLE_EQ(snap_step_size(2.0, 1e-3, request), 0.25);
  EXPECT_DOUBLE_EQ(snap_step_size(-2.0, 1e-3, request), 0.25) << "a size, without sign";
  EXPECT_DOUBLE_EQ(snap_step_size(2.0, 0.5, request), 0.5);
  // The retry lands on that size, so the snap test sees the step it sized.
  EXPECT_DOUBLE_EQ(retry_sub_step(2.0, 2.0, 0.5, SolveStatus::kMaxIterations, request),
                   snap_step_size(2.0, 0.5, request));
}

}  // namespace
}  // namespace modalfold
