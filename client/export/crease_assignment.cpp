#include "client/export/crease_assignment.h"

#include <cmath>
#include <numbers>

#include "client/export/folding_sequence.h"
#include "core/common/enum_table.h"

namespace modalfold {

CreaseKind crease_kind(double hinge_angle_rad) {
  if (!(std::abs(hinge_angle_rad) >= kFlatHingeAngleRad)) return CreaseKind::kFlat;
  return hinge_angle_rad > 0.0 ? CreaseKind::kMountain : CreaseKind::kValley;
}

double fold_angle_degrees(double hinge_angle_rad) {
  if (crease_kind(hinge_angle_rad) == CreaseKind::kFlat) return 0.0;
  return -hinge_angle_rad * 180.0 / std::numbers::pi;
}

const char* fold_assignment(CreaseKind kind) {
  static constexpr TableRow<CreaseKind, const char*> kAssignments[] = {
      {CreaseKind::kMountain, "M"}, {CreaseKind::kValley, "V"}, {CreaseKind::kFlat, "F"}};
  return lookup_or(kAssignments, kind, "U");
}

}  // namespace modalfold
