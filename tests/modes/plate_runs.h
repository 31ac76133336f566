#pragma once
/// The runs a plate test compares with theory, computed once for its suite.

#include <gtest/gtest.h>

#include <map>
#include <utility>

#include "core/model/sheet_spec.h"

namespace modalfold::testing {

/// measure(cells, bending) for both bending models at every resolution, keyed by
/// (cells, model): a plate test's runs, computed once for its suite.
template <class Measured, class Resolutions, class Measure>
std::map<std::pair<int, BendingModel>, Measured> measure_both_models(const Resolutions& resolutions,
                                                                     const Measure& measure) {
  std::map<std::pair<int, BendingModel>, Measured> runs;
  for (BendingModel bending : {BendingModel::kShapeOperator, BendingModel::kHinge}) {
    for (int cells : resolutions)
      runs.emplace(std::make_pair(cells, bending), measure(cells, bending));
  }
  return runs;
}

/// The fixture of a suite over such runs: its SetUpTestSuite calls measure_once, its tests
/// read the runs by (cells, model).
template <class Measured>
class PlateRunsSuite : public ::testing::Test {
 protected:
  using Runs = std::map<std::pair<int, BendingModel>, Measured>;

  template <class Resolutions, class Measure>
  static void measure_once(const Resolutions& resolutions, const Measure& measure) {
    runs_ = new Runs(measure_both_models<Measured>(resolutions, measure));
  }
  static void TearDownTestSuite() {
    delete runs_;
    runs_ = nullptr;
  }
  static const Measured& measured(int cells, BendingModel bending) {
    return runs_->at({cells, bending});
  }

 private:
  static inline Runs* runs_ = nullptr;
};

}  // namespace modalfold::testing
