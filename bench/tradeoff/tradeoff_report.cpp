#include "bench/tradeoff/tradeoff_report.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "bench/tradeoff/report_files.h"
#include "client/export/image.h"
#include "client/export/plot_png.h"
#include "client/export/png_io.h"
#include "scene/solver_settings.h"

namespace modalfold::bench {
namespace {

constexpr int kPanelWidth = 720;   ///< [px]
constexpr int kPanelHeight = 460;  ///< [px]

std::string sci(double value) {
  if (!std::isfinite(value)) return "—";
  return fmt::format("{:.2e}", value);
}

std::string secs(double value) { return fmt::format("{:.3f}", value); }

/// An error cell: "reference" for the reference itself (0 by construction), "—" if not compared.
std::string error_cell(bool is_reference, bool compared, const std::string& text) {
  if (is_reference) return "reference";
  return compared ? text : "—";
}
std::string mode_error(const CaseRow& row, double value) {
  return error_cell(row.is_mode_reference, row.modes_compared, sci(value));
}
std::string mode_mac(const CaseRow& row, double value) {
  return error_cell(row.is_mode_reference, row.modes_compared, fmt::format("{:.6f}", value));
}
std::string fold_error(const CaseRow& row, double value) {
  return error_cell(row.is_fold_reference, row.folds_compared, sci(value));
}

scene::QualitySettings resolved(v1::Quality quality) {
  v1::SolverSettings settings;
  settings.set_quality(quality);
  return scene::resolve_quality(settings);
}

/// Geometric mean over resolutions of (quality's seconds / balanced's seconds).
double time_ratio(const Study& study, BendingModel bending, v1::Quality quality, bool fold) {
  double log_sum = 0.0;
  int n = 0;
  for (int r : study.plan.resolutions) {
    const CaseRow* a = find_row(study, r, bending, quality);
    const CaseRow* b = find_row(study, r, bending, v1::QUALITY_BALANCED);
    if (a == nullptr || b == nullptr) continue;
    const double ta = fold ? a->fold.seconds : a->modes.seconds;
    const double tb = fold ? b->fold.seconds : b->modes.seconds;
    if (ta > 0 && tb > 0) {
      log_sum += std::log(ta / tb);
      ++n;
    }
  }
  return n > 0 ? std::exp(log_sum / n) : std::numeric_limits<double>::quiet_NaN();
}

std::string default_quality_name() {
  const scene::QualitySettings unspecified = resolved(v1::QUALITY_UNSPECIFIED);
  for (v1::Quality q : {v1::QUALITY_DRAFT, v1::QUALITY_BALANCED, v1::QUALITY_PRECISE}) {
    const scene::QualitySettings s = resolved(q);
    if (s.newton.tolerance == unspecified.newton.tolerance &&
        s.modes.tolerance == unspecified.modes.tolerance &&
        s.extrapolation_steps == unspecified.extrapolation_steps) {
      return quality_name(q);
    }
  }
  return "none of the presets";
}

void preset_table(std::string& md) {
  md += "| setting | draft | balanced | precise |\n|---|---|---|---|\n";
  const scene::QualitySettings q[3] = {resolved(v1::QUALITY_DRAFT), resolved(v1::QUALITY_BALANCED),
                                       resolved(v1::QUALITY_PRECISE)};
  const auto row = [&](const char* name, auto get) {
    md += fmt::format("| {} | {} | {} | {} |\n", name, get(q[0]), get(q[1]), get(q[2]));
  };
  row("Newton tolerance (× force scale)",
      [](const auto& s) { return fmt::format("{:g}", s.newton.tolerance); });
  row("Newton max iterations",
      [](const auto& s) { return fmt::format("{}", s.newton.max_iterations); });
  row("Armijo constant", [](const auto& s) { return fmt::format("{:g}", s.newton.armijo); });
  row("backtrack factor", [](const auto& s) { return fmt::format("{:g}", s.newton.backtrack); });
  row("line-search steps",
      [](const auto& s) { return fmt::format("{}", s.newton.max_line_search_steps); });
  row("eigen-solver tolerance",
      [](const auto& s) { return fmt::format("{:g}", s.modes.tolerance); });
  row("Krylov size (0 = max(2k+1, k+20))",
      [](const auto& s) { return fmt::format("{}", s.modes.krylov_size); });
  row("extrapolation steps",
      [](const auto& s) { return fmt::format("{}", s.extrapolation_steps); });
  row("min sub-step fraction",
      [](const auto& s) { return fmt::format("1/{:g}", 1.0 / s.min_step_fraction); });
  row("contact d̂ / mean edge length",
      [](const auto& s) { return fmt::format("{:g}", s.contact_activation_fraction); });
}

void results_table(const Study& study, BendingModel bending, std::string& md) {
  md += fmt::format("### {}\n\n", bending_name(bending));
  md +=
      "| mesh (vertices) | preset | 20 modes CPU / wall [s] | peak [MiB] | max λ err | mean λ err "
      "| "
      "min MAC (group) | min MAC (index) | fold CPU / wall [s] | peak [MiB] | Newton it. / steps | "
      "shape distance | strain err |\n";
  md += "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const CaseRow& row : study.rows) {
    if (row.key.bending != bending) continue;
    std::string modes = "failed: " + row.modes.error;
    if (row.modes.ok) {
      modes = fmt::format("{} / {} | {:.0f} | {} | {} | {} | {}", secs(row.modes.seconds),
                          secs(row.modes.wall_seconds), row.modes.peak_mib,
                          mode_error(row, row.mode_accuracy.max_eigenvalue_error),
                          mode_error(row, row.mode_accuracy.mean_eigenvalue_error),
                          mode_mac(row, row.mode_accuracy.min_subspace_mac),
                          mode_mac(row, row.mode_accuracy.min_plain_mac));
    } else {
      modes += " | | | | |";
    }
    std::string fold =
        (row.fold.error == "not run" ? row.fold.error : "failed: " + row.fold.error) + " | | | |";
    if (row.fold.ok) {
      fold = fmt::format("{} / {} | {:.0f} | {} / {}{} | {} | {}", secs(row.fold.seconds),
                         secs(row.fold.wall_seconds), row.fold.peak_mib, row.fold.newton_iterations,
                         row.fold.steps, row.fold.completed ? "" : " (incomplete)",
                         fold_error(row, row.fold_accuracy.shape_distance),
                         fold_error(row, row.fold_accuracy.strain_error));
    }
    md += fmt::format("| {0}x{0} ({1}) | {2} | {3} | {4} |\n", row.key.resolution, row.vertices,
                      quality_name(row.key.quality), modes, fold);
  }
  md += "\n";
}

std::string solver_error(const CaseRow& row, double value) {
  return error_cell(row.is_fold_reference, row.fold_solver_compared, sci(value));
}

void cost_table(const Study& study, std::string& md) {
  const int fine = study.plan.reference_resolution();
  md += fmt::format(
      "| model | preset | 20 modes time ÷ balanced | fold time ÷ balanced | max λ err at {0}x{0} | "
      "fold mesh | shape distance | strain err | same d̂: shape distance | same d̂: strain "
      "err |\n|---|---|---|---|---|---|---|---|---|---|\n",
      fine);
  for (BendingModel bending : study.plan.models) {
    const int fold_fine = study.plan.fold_reference_resolution(bending);
    for (v1::Quality quality : study.plan.qualities) {
      const CaseRow* row = find_row(study, fine, bending, quality);
      const CaseRow* fold_row = find_row(study, fold_fine, bending, quality);
      if (row == nullptr || fold_row == nullptr) continue;
      md += fmt::format("| {} | {} | {:.2f} | {:.2f} | {} | {}x{} | {} | {} | {} | {} |\n",
                        bending_name(bending), quality_name(quality),
                        time_ratio(study, bending, quality, false),
                        time_ratio(study, bending, quality, true),
                        mode_error(*row, row->mode_accuracy.max_eigenvalue_error), fold_fine,
                        fold_fine, fold_error(*fold_row, fold_row->fold_accuracy.shape_distance),
                        fold_error(*fold_row, fold_row->fold_accuracy.strain_error),
                        solver_error(*fold_row, fold_row->fold_solver_accuracy.shape_distance),
                        solver_error(*fold_row, fold_row->fold_solver_accuracy.strain_error));
    }
  }
  md += fmt::format(
      "\nRatios are geometric means over the resolutions. On the reference meshes ({0}x{0} for "
      "modes; for folds {1}) the errors of draft and balanced are against precise on the same "
      "mesh; for comparison, the discretisation error is the precise row one resolution coarser "
      "in the tables below. The presets also differ in the contact activation distance d̂, which "
      "is part of the energy, so a fold's difference from precise is partly a different contact "
      "model; the *same d̂* columns hold each fold against precise run with that preset's d̂ "
      "(solver error only), and the recommendation uses those.\n\n",
      fine, fold_reference_text(study.plan));
}

void scaling_table(const Study& study, std::string& md) {
  md += "| task | model |";
  for (int r : study.plan.resolutions) md += fmt::format(" {0}x{0} CPU [s] |", r);
  md += " exponent |\n|---|---|";
  for (size_t i = 0; i < study.plan.resolutions.size(); ++i) md += "---|";
  md += "---|\n";
  for (const ScalingRow& row : study.scaling) {
    md += fmt::format("| {} | {} |", row.task, bending_name(row.bending));
    for (double s : row.seconds)
      md += fmt::format(" {} |", std::isfinite(s) ? fmt::format("{:.4g}", s) : "—");
    md += fmt::format(" {:.2f} |\n", row.exponent);
  }
  md +=
      "\nExponent: least-squares slope of log(time) against log(vertex count) over the "
      "resolutions (1 = linear). Assembly, factorization and the Newton iteration are timed "
      "on a bent state z = 0.3 x² (rest-state Hessian for the factorization), repeated for at "
      "least 0.3 s; modes and extrapolation are the balanced cases above (one run each).\n\n";
}

void groups_section(const Study& study, std::string& md) {
  for (size_t m = 0; m < study.plan.models.size(); ++m) {
    const Eigen::VectorXd& lambda = study.reference_flexible[m];
    if (lambda.size() < kComparedModes) continue;
    md += fmt::format("* {}: ", bending_name(study.plan.models[m]));
    const auto groups = degenerate_groups(lambda.head(kComparedModes));
    for (const auto& group : groups) {
      md += "{";
      for (size_t g = 0; g < group.size(); ++g) {
        md += fmt::format("{}{:.5g}", g > 0 ? ", " : "", lambda[group[g]]);
      }
      md += "} ";
    }
    md += "\n";
  }
}

/// Largest |relative error| of a plate case; NaN when it failed.
double plate_max_error(const CaseRow* row) {
  return row != nullptr && row->plate.ok ? row->plate.relative_error.cwiseAbs().maxCoeff()
                                         : std::numeric_limits<double>::quiet_NaN();
}

/// Per model, the observed convergence order of the largest plate error under refinement
/// (precise rows; the presets agree on modes), and λ_h/λ of the lowest mode on the finest mesh.
void plate_convergence(const Study& study, BendingModel bending, std::string& md) {
  md += fmt::format("* {}: largest error", bending_name(bending));
  const std::vector<int>& res = study.plan.resolutions;
  for (size_t i = 0; i < res.size(); ++i) {
    const double e = plate_max_error(find_row(study, res[i], bending, v1::QUALITY_PRECISE));
    md += fmt::format(" {}x{} {}", res[i], res[i], sci(e));
    if (i > 0) {
      const double coarser =
          plate_max_error(find_row(study, res[i - 1], bending, v1::QUALITY_PRECISE));
      md += fmt::format(" (order {:.2f})",
                        std::log(coarser / e) / std::log(static_cast<double>(res[i]) / res[i - 1]));
    }
    md += i + 1 < res.size() ? "," : "";
  }
  const CaseRow* finest = find_row(study, res.back(), bending, v1::QUALITY_PRECISE);
  if (finest != nullptr && finest->plate.ok) {
    md += fmt::format("; on {0}x{0} λ_h/λ of the lowest mode is {1:.4f}", res.back(),
                      1.0 + finest->plate.relative_error[0]);
  }
  md += ".\n";
}

void plate_section(const Study& study, std::string& md) {
  const std::vector<PlateMode> plate = plate_reference();
  md += fmt::format(
      "The same sheet with every boundary vertex pinned (w = 0; the edges rotate freely and "
      "neither bending energy has a term on a boundary edge, so no moment acts across them: "
      "simple support) against "
      "the exact eigenvalues of the simply supported Kirchhoff plate, valid for any ν: "
      "λ_mn = D π⁴ (m² + n²)² / (a⁴ ρ h), D = Y h³ / (12 (1 − ν²)) (Leissa 1969, §4.1); "
      "λ₁₁ = {:.4g} s⁻². Modes are matched by eigenvalue order (in-plane and transverse motion "
      "decouple at the flat rest state and the in-plane modes are ~(a/h)² times stiffer, so "
      "the lowest ones are transverse; pinning only z gives the same eigenvalues). "
      "Cells: signed relative error (λ_h − λ)/λ; (m, n) and (n, m) are degenerate pairs of the "
      "plate. Min MAC: cos² of the angle between each discrete mode and the span of its analytic "
      "pair sampled at the vertices. Split: the largest relative spread (max − min)/mean of a "
      "discrete pair, the mesh's splitting of the degeneracy.\n\n",
      plate.front().eigenvalue);
  for (BendingModel bending : study.plan.models) {
    md += fmt::format("### {}\n\n| mesh | preset |", bending_name(bending));
    for (const PlateMode& mode : plate) md += fmt::format(" ({},{}) |", mode.m, mode.n);
    md += " max abs | min MAC | split |\n|---|---|";
    for (size_t k = 0; k < plate.size() + 3; ++k) md += "---|";
    md += "\n";
    for (const CaseRow& row : study.rows) {
      if (row.key.bending != bending) continue;
      md += fmt::format("| {0}x{0} | {1} |", row.key.resolution, quality_name(row.key.quality));
      if (!row.plate.ok) {
        md += fmt::format(" failed: {} |\n", row.plate.error);
        continue;
      }
      for (double e : row.plate.relative_error) md += fmt::format(" {:+.2e} |", e);
      md +=
          fmt::format(" {} | {:.6f} | {} |\n", sci(row.plate.relative_error.cwiseAbs().maxCoeff()),
                      row.plate.subspace_mac.minCoeff(), sci(row.plate.max_pair_splitting));
    }
    md += "\n";
  }
  md += "Convergence (precise; order = −d log(error) / d log(cells)):\n\n";
  for (BendingModel bending : study.plan.models) plate_convergence(study, bending, md);
  md += "\n";
}

}  // namespace

Status write_tradeoff_markdown(const Study& study, const std::string& path,
                               const std::string& plot_name) {
  const int fine = study.plan.reference_resolution();
  std::string md;
  md += "# Speed versus accuracy, measured\n\n";
  md += fmt::format(
      "Written by `bench/tradeoff_bench` (issue #10) on {} in {:.0f} s of wall time. The machine "
      "has 2 cores shared with other work: its 1-minute load average was {:.1f} when the run "
      "started and {:.1f} when it ended. Times are therefore the CPU time of the case's process "
      "(all its threads), which load inflates far less than wall time; the case tables give the "
      "wall time of the same run beside it (on an idle machine the two agree within the OpenMP "
      "team's share: the cases run one assembly thread). Ratios, fits and the recommendation use "
      "CPU time. Ratios between rows of one run are more trustworthy than the numbers themselves. "
      "Regenerate with `./build/bench/tradeoff_bench --out docs` (add `--quick` for a smoke "
      "run).\n\n",
      study.date, study.wall_seconds, study.load_before, study.load_after);
  md += fmt::format(
      "**Setup.** The free square sheet of side {} m, the paper's material (Y = 4 MPa, ν = 0.2, "
      "h = 1 mm, ρ = 500 kg/m³), every cell split by its falling diagonal, lumped mass, one "
      "thread. Each case runs in its own forked process and its peak memory is that process's "
      "ru_maxrss (so peaks are not cumulative; they include the process's few-MiB baseline, and "
      "for the fold the modes computed before it). (a) the {} smallest modes (6 rigid ones "
      "included); (b) mode {} (full-spectrum index) extrapolated by the strain-space method, with "
      "the preset's steps, adaptive sub-steps and self-contact on auto, to one physical state on "
      "every mesh: the amplitude c·sqrt(uᵀMu) (mass norm) at which the mode's linearised fold "
      "angle is {}° on the {}x{} sheet. A fold angle is per hinge: for one smooth shape it halves "
      "with each refinement, so \"{}° on every mesh\" would compare ever tighter folds instead of "
      "one fold resolved ever better. Its time excludes the modes; (c) the modes of the same sheet "
      "simply supported, against plate theory (see *Plate theory*). The reference is {}x{} with "
      "the "
      "precise preset, per bending model; for the folds {} (`StudyPlan` in "
      "bench/tradeoff/tradeoff_study.h).\n\n",
      kSheetSize, kModeCount, kFoldMode, kFoldAngleDeg, kFoldTargetResolution,
      kFoldTargetResolution, kFoldAngleDeg, fine, fine, fold_reference_text(study.plan));
  md +=
      "**Measures.** λ err: relative error of each of the first 10 non-rigid eigenvalues. "
      "MAC: coarse mode shapes are interpolated to the reference mesh (the grids nest, so the "
      "coarse mesh's linear interpolant at the fine vertices is exact for the geometry). The "
      "symmetric square has degenerate pairs that the half-turn-symmetric triangulation splits "
      "only slightly, so a coarse mode may be any combination within its pair: *MAC (group)* is "
      "cos² of the angle between the coarse mode and the span of the reference modes of its "
      "degenerate group (eigenvalues within 1 % of each other), the largest MAC against any "
      "combination of them; *MAC (index)* compares with the same-index reference mode only. "
      "Shape distance: RMS vertex distance of the final folded sheet from the reference's after "
      "the best rigid alignment (and of its mirror image, since a mode's sign is arbitrary), "
      "over the side length. Strain err: relative error of the final maximum in-plane (Green) "
      "strain.\n\n";

  md += "## Presets as measured\n\n";
  preset_table(md);
  md +=
      "\nThe table lives once, in `scene/solver_settings.h`; every entry can be overridden by "
      "a `solver` field of the scene (or `schedule.steps`, `contact.activation_distance`). "
      "A derived d̂ is lowered to a quarter of the sheet's clearance at rest where that is "
      "smaller (meshes of slivers; never on the regular meshes measured here).\n\n";

  md += "## What each preset costs and buys\n\n";
  cost_table(study, md);

  md += "## All cases\n\n";
  for (BendingModel bending : study.plan.models) results_table(study, bending, md);
  md += fmt::format("![error against CPU time]({})\n\n", plot_name);
  md +=
      "Plot: top, largest eigenvalue error of the 20-mode computation against its CPU time; "
      "bottom, shape distance of the fold against its CPU time; points are resolutions, "
      "coarse to fine. The reference itself (error 0) is not drawn.\n\n";

  md += "## Scaling with the mesh\n\n";
  scaling_table(study, md);

  md += "## Degenerate groups of the reference (first 10 non-rigid eigenvalues [s⁻²])\n\n";
  groups_section(study, md);
  md += "\n";

  md += "## Plate theory: the simply supported square\n\n";
  plate_section(study, md);

  md += "## The default preset\n\n";
  md += fmt::format("The data recommends **{}**. {}\n\n", quality_name(study.recommended),
                    study.recommendation_reason);
  md += fmt::format("The code's default (quality unspecified) is **{}**.\n\n",
                    default_quality_name());
  md += hand_written_block(read_hand_written(path));
  return write_file_atomically(path, md);
}

Status write_tradeoff_plot(const Study& study, const std::string& path) {
  Image canvas = make_image(2 * kPanelWidth, 2 * kPanelHeight, kWhite);
  for (size_t m = 0; m < study.plan.models.size() && m < 2; ++m) {
    const BendingModel bending = study.plan.models[m];
    for (int fold = 0; fold < 2; ++fold) {
      PlotSpec spec;
      spec.width = kPanelWidth;
      spec.height = kPanelHeight;
      spec.log_y = true;
      spec.title =
          fmt::format("{}: {}", bending_name(bending), fold ? "fold of mode 10" : "20 modes");
      spec.x_label = "log10 CPU time [s]";
      spec.y_label = fold ? "shape distance / side" : "max eigenvalue error";
      for (v1::Quality quality : study.plan.qualities) {
        PlotSeries series;
        series.label = quality_name(quality);
        for (int r : study.plan.resolutions) {
          const CaseRow* row = find_row(study, r, bending, quality);
          if (row == nullptr) continue;
          const bool compared = fold ? row->folds_compared : row->modes_compared;
          const double seconds = fold ? row->fold.seconds : row->modes.seconds;
          const int reference = fold ? study.plan.fold_reference_resolution(bending)
                                     : study.plan.reference_resolution();
          const bool is_reference = r == reference && quality == v1::QUALITY_PRECISE;
          if (!compared || is_reference || !(seconds > 0)) continue;
          series.x.push_back(std::log10(seconds));
          series.y.push_back(fold ? row->fold_accuracy.shape_distance
                                  : row->mode_accuracy.max_eigenvalue_error);
        }
        spec.series.push_back(std::move(series));
      }
      blit(canvas, plot_lines(spec), static_cast<int>(m) * kPanelWidth, fold * kPanelHeight);
    }
  }
  return write_png(canvas, path);
}

}  // namespace modalfold::bench
