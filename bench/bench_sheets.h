#pragma once
/// The sheets, modes and folds the bench programs share.

#include <utility>

#include "core/folding/extrapolation.h"
#include "core/mesh/mesh_generators.h"
#include "core/model/sheet.h"
#include "core/modes/linear_modes.h"

namespace modalfold::bench {

/// A free sheet's first six modes are its rigid motions: the first flexible mode's index.
inline constexpr int kFirstFlexibleMode = 6;

/// The 0.2 m square of cells × cells uniform cells, the paper's default material and hinge
/// bending (the 40×40 sheet of the scale and contact rows).
inline Sheet square_sheet(int cells) {
  SheetSpec spec;
  spec.mesh =
      std::move(rectangle_sheet(0.2, 0.2, cells, cells, TriangulationPattern::kUniform)).value();
  return std::move(Sheet::create(std::move(spec))).value();
}

/// The sheet's `count` lowest modes (lumped mass); a bench without them has nothing to time.
inline LinearModes lowest_modes(const Sheet& sheet, int count) {
  ModeOptions options;
  options.count = count;
  return std::move(compute_linear_modes(sheet, options)).value();
}

/// A fold along one mode to `degrees` of linearised fold angle in `steps` steps, contact on.
inline ExtrapolationRequest contact_fold(int mode, double degrees, int steps) {
  ExtrapolationRequest request;
  request.modes = {{mode, 1.0}};
  request.max_linearised_fold_angle_deg = degrees;
  request.steps = steps;
  request.contact.mode = ContactMode::kOn;
  return request;
}

}  // namespace modalfold::bench
