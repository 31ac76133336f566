#pragma once
/// The whole study: which cases run, their results and accuracies, the scaling fits, and
/// the preset the data recommends as the default.

#include <string>
#include <vector>

#include "bench/tradeoff/tradeoff_accuracy.h"
#include "bench/tradeoff/tradeoff_cases.h"

namespace modalfold::bench {

struct StudyPlan {
  std::vector<int> resolutions;  ///< ascending; each divides the last (the reference's)
  /// Case (b) runs at the resolutions up to these, its reference per model: folds cost far
  /// more than modes (hundreds of Newton iterations), and the shape operator's more than the
  /// hinge's, so either may stop before the modes' reference.
  int max_fold_resolution = 80;
  int max_shape_operator_fold_resolution = 80;
  std::vector<BendingModel> models{BendingModel::kHinge, BendingModel::kShapeOperator};
  std::vector<v1::Quality> qualities{v1::QUALITY_DRAFT, v1::QUALITY_BALANCED, v1::QUALITY_PRECISE};
  int reference_resolution() const { return resolutions.back(); }
  int fold_reference_resolution(BendingModel bending) const;
  bool folds_at(int resolution, BendingModel bending) const {
    return resolution <= fold_reference_resolution(bending);
  }
};

struct CaseRow {
  CaseKey key;
  int vertices = 0;
  ModesCase modes;
  FoldCase fold;
  PlateCase plate;             ///< the same sheet simply supported, against plate theory
  ModeAccuracy mode_accuracy;  ///< valid when both this and the reference case are ok
  FoldAccuracy fold_accuracy;
  /// At the fold reference resolution: against the precise preset run with this row's
  /// contact d̂ (the same energy), so only solver settings differ; the accuracy rule uses it.
  FoldAccuracy fold_solver_accuracy;
  bool modes_compared = false;
  bool folds_compared = false;
  bool fold_solver_compared = false;
  /// This row is the modes' (or the folds') reference itself: its errors would be 0 by
  /// construction, so it is not compared and the tables say "reference".
  bool is_mode_reference = false;
  bool is_fold_reference = false;
};

struct ScalingRow {
  BendingModel bending = BendingModel::kHinge;
  std::string task;
  std::vector<double> vertices;
  std::vector<double> seconds;  ///< per resolution, same order
  double exponent = 0.0;        ///< least-squares slope of log time vs log vertex count
};

struct Study {
  StudyPlan plan;
  std::vector<CaseRow> rows;
  /// Folds at the fold reference resolution with the precise preset and another preset's
  /// contact d̂ (key.contact_activation_fraction set): the solver references of presets whose
  /// d̂ differs from precise's.
  std::vector<CaseRow> solver_references;
  std::vector<ScalingRow> scaling;
  /// Reference non-rigid eigenvalues per model (for the degenerate-group listing).
  std::vector<Eigen::VectorXd> reference_flexible;
  double wall_seconds = 0.0;
  double load_before = 0.0;  ///< 1-minute load average when the run started
  double load_after = 0.0;
  std::string date;  ///< UTC, ISO 8601
  v1::Quality recommended = v1::QUALITY_BALANCED;
  std::string recommendation_reason;
};

/// Runs every case (progress on stderr), then compares against the reference and fits.
Study run_study(const StudyPlan& plan);

/// Fills the rows' accuracies (modes and folds against the precise reference, folds at the
/// fold reference resolution against their same-d̂ solver reference) and marks the
/// reference rows themselves, which are not compared.
void compare_against_reference(Study& study);

/// Sets study.recommended and the reason: the cheapest preset whose solver error is a small
/// share of the discretisation error (precise when none qualifies).
void recommend(Study& study);

/// Least-squares slope of log y against log x (x, y > 0; at least two points).
double log_log_slope(const std::vector<double>& x, const std::vector<double>& y);

const CaseRow* find_row(const Study& study, int resolution, BendingModel bending,
                        v1::Quality quality);

/// "80x80 (hinge), 40x40 (shape_operator)": each model's fold reference mesh, for the report.
std::string fold_reference_text(const StudyPlan& plan);

}  // namespace modalfold::bench
