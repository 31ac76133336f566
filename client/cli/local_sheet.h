#pragma once
/// The scene's sheet built on this machine: validating the scene before anything is sent,
/// and the mesh (connectivity, hinges) that turns streamed step positions into files —
/// OBJ meshes and the export library's FoldingSequence. Per-face strain and per-hinge angle
/// of a frame come from core's Sheet, the one place they are defined.

#include <string>

#include "client/export/folding_sequence.h"
#include "core/common/status.h"
#include "core/folding/extrapolation.h"
#include "core/model/sheet.h"
#include "core/modes/linear_modes.h"
#include "modalfold/v1/scene.pb.h"

namespace modalfold::cli {

class LocalSheet {
 public:
  /// Validates and converts the scene (scene library) and builds the Sheet. Errors are the
  /// scene library's (INVALID_ARGUMENT naming the field, NOT_FOUND for a missing mesh file).
  static StatusOr<LocalSheet> build(const v1::Scene& scene);
  /// From a spec whose mesh is already valid (a display copy of the scene's sheet).
  static StatusOr<LocalSheet> build(SheetSpec spec);

  const Sheet& sheet() const { return sheet_; }
  const TriangleMesh& mesh() const { return sheet_.mesh(); }
  int dof_count() const { return sheet_.dof_count(); }
  /// Modes the sheet can be asked for, 0 .. mode_count() - 1 (the server's limit too).
  int mode_count() const { return max_mode_count(sheet_); }

  /// The mesh with a step's positions (3n) in place of the rest positions.
  TriangleMesh deformed(const Eigen::VectorXd& positions) const;
  /// Writes a step's positions as OBJ.
  /// OBJ, or binary PLY when `path` ends in ".ply".
  Status write_step_mesh(const StepRecord& step, const std::string& path) const;

  /// An empty sequence on this mesh: faces, rest positions (centred at their centroid, like
  /// step positions), hinge and boundary edges.
  FoldingSequence sequence(const std::string& title) const;
  /// One frame from a step that carries positions.
  FoldingFrame frame(const StepRecord& step) const;

 private:
  explicit LocalSheet(Sheet sheet) : sheet_(std::move(sheet)) {}
  Sheet sheet_;
};

}  // namespace modalfold::cli
