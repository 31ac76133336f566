#pragma once
/// The runs a plate test compares with theory, computed once for its suite.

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

}  // namespace modalfold::testing
