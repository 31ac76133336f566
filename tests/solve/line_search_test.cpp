#include "core/solve/line_search.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace modalfold {
namespace {

// E(α) = (α − a)² along a step whose slope at 0 is E'(0) = −2a.
double parabola(double alpha, double a) { return (alpha - a) * (alpha - a); }

TEST(LineSearch, AcceptsTheFullStepWhenItDecreasesEnough) {
  const double a = 1.0;
  const auto out = armijo_backtracking(NewtonOptions{}, parabola(0.0, a), -2.0 * a, 1.0,
                                       [&](double alpha) { return parabola(alpha, a); });
  EXPECT_TRUE(out.accepted);
  EXPECT_EQ(out.alpha, 1.0);
}

TEST(LineSearch, BacktracksUntilArmijoHolds) {
  // Minimum at 0.2; with armijo = 0.5 a parabola accepts exactly α <= 0.2. α = 1 and 0.5
  // raise the energy, 0.25 lowers it but not enough, 0.125 is accepted.
  const double a = 0.2;
  NewtonOptions options;
  options.armijo = 0.5;
  std::vector<double> tried;
  const auto out = armijo_backtracking(options, parabola(0.0, a), -2.0 * a, 1.0, [&](double alpha) {
    tried.push_back(alpha);
    return parabola(alpha, a);
  });
  EXPECT_TRUE(out.accepted);
  EXPECT_EQ(out.alpha, 0.125);
  EXPECT_EQ(tried, (std::vector<double>{1.0, 0.5, 0.25, 0.125}));
  // The accepted trial's energy comes back with it (a caller need not evaluate it again).
  EXPECT_EQ(out.energy, parabola(0.125, a));
}

TEST(LineSearch, NonFiniteTrialsAreRejectedAndTheBudgetEnds) {
  NewtonOptions options;
  options.max_line_search_steps = 5;
  int calls = 0;
  const auto out = armijo_backtracking(options, 1.0, -1.0, 1.0, [&](double) {
    ++calls;
    return std::numeric_limits<double>::quiet_NaN();
  });
  EXPECT_FALSE(out.accepted);
  EXPECT_EQ(out.alpha, 0.0);
  EXPECT_EQ(calls, 5);
}

TEST(LineSearch, RoundOffHookIsAskedOnlyForAFirstTrialLostInRoundOff) {
  const double e0 = 1.0;
  int asked = 0;
  auto hook = [&](double) {
    ++asked;
    return true;
  };
  // The first trial's energy equals e0 up to one ulp: no Armijo decrease, but round-off.
  const auto flat = armijo_backtracking(
      NewtonOptions{}, e0, -1e-3, 1.0, [&](double) { return std::nextafter(e0, 2.0); }, hook);
  EXPECT_TRUE(flat.accepted);
  EXPECT_EQ(flat.alpha, 1.0);
  EXPECT_EQ(flat.energy, std::nextafter(e0, 2.0));
  EXPECT_EQ(asked, 1);
  // A clear increase is not round-off: the hook is not asked and the search backtracks.
  asked = 0;
  const auto rising = armijo_backtracking(
      NewtonOptions{}, e0, -1.0, 1.0, [&](double alpha) { return e0 + alpha; }, hook);
  EXPECT_FALSE(rising.accepted);
  EXPECT_EQ(asked, 0);
}

TEST(ExpandWhileDecreasing, DoublesToTheLowestEnergySeenAndEndsThere) {
  // Minimum at 10: from 1, the energies at 2, 4 and 8 fall, at 16 it rises.
  std::vector<double> tried;
  const double alpha = expand_while_decreasing(1.0, parabola(1.0, 10.0), 8, [&](double a) {
    tried.push_back(a);
    return parabola(a, 10.0);
  });
  EXPECT_EQ(alpha, 8.0);
  EXPECT_EQ(tried, (std::vector<double>{2.0, 4.0, 8.0, 16.0, 8.0}));
}

TEST(ExpandWhileDecreasing, KeepsTheStepWhenDoublingDoesNotHelpAndStopsAtItsLimit) {
  std::vector<double> tried;
  auto record = [&](double minimum) {
    return [&tried, minimum](double a) {
      tried.push_back(a);
      return parabola(a, minimum);
    };
  };
  // Minimum at 1: the doubled step is worse; the last trial is the kept step's.
  EXPECT_EQ(expand_while_decreasing(1.0, 0.0, 8, record(1.0)), 1.0);
  EXPECT_EQ(tried.back(), 1.0);
  // Minimum far away: two doublings allowed, two taken.
  tried.clear();
  EXPECT_EQ(expand_while_decreasing(1.0, parabola(1.0, 1e6), 2, record(1e6)), 4.0);
  EXPECT_EQ(tried.back(), 4.0);
  // A non-finite trial is no decrease.
  EXPECT_EQ(expand_while_decreasing(1.0, 1.0, 8,
                                    [](double) { return std::numeric_limits<double>::infinity(); }),
            1.0);
}

}  // namespace
}  // namespace modalfold
