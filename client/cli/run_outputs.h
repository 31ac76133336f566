#pragma once
/// The files of `modalfold run`: per mode, the strain-space fold as a FoldingSequence and its
/// pictures and exchange formats (filmstrip.png, plot.png against the linear baseline,
/// sequence.glb, sequence.fold, pattern.svg); at the top, report.html and modes.json.
/// Per-step OBJ files and steps.csv are written while the steps stream in (cmd_run.cpp).

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "client/client.h"
#include "client/export/folding_sequence.h"
#include "core/folding/extrapolation.h"

namespace modalfold::cli {

/// One mode of the run: its strain-space fold and the linear baseline on the same schedule.
struct ModeRun {
  int mode = 0;
  double eigenvalue = 0.0;
  FoldingSequence sequence;              ///< strain-space frames, one per step
  std::vector<StepRecord> strain_steps;  ///< positions dropped once in `sequence`
  std::vector<StepRecord> linear_steps;
  ExtrapolationSummary strain_summary;
  ExtrapolationSummary linear_summary;
  std::string failure;                ///< empty when both extrapolations completed
  double fold_angle_asked_deg = 0.0;  ///< the schedule's end
  bool linearised = false;            ///< the angle asked is linearised, not measured

  /// The last strain-space step's measured largest fold angle [deg]; 0 without steps.
  double fold_angle_reached_deg() const {
    return strain_steps.empty() ? 0.0 : strain_steps.back().max_fold_angle_deg;
  }

  /// Folder name relative to the run's output: "mode_<k>".
  std::string folder() const { return "mode_" + std::to_string(mode); }
};

/// filmstrip.png, plot.png, sequence.glb, sequence.fold and pattern.svg in `mode_dir`
/// (pictures and formats that need at least one frame are skipped without frames).
Status write_mode_files(const std::filesystem::path& mode_dir, const ModeRun& run);

/// report.html in `out_dir`, one section per mode, referring to the per-mode files.
Status write_run_report(const std::filesystem::path& out_dir, const std::string& title,
                        const std::string& summary, const std::vector<ModeRun>& runs);

/// Writes `json` (pretty-printed) to `path`.
Status write_json_file(const std::filesystem::path& path, const nlohmann::ordered_json& json);

/// The stdout summary table: mode, eigenvalue, fold angle asked (an L suffix: linearised) and
/// reached by the last step, max strain (and the linear baseline's), Newton iterations,
/// converged.
std::string run_summary_table(const std::vector<ModeRun>& runs);

}  // namespace modalfold::cli
