#include "client/cli/run_outputs.h"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>

#include "client/export/fold_export.h"
#include "client/export/gltf_export.h"
#include "client/export/plot_png.h"
#include "client/export/png_io.h"
#include "client/export/render_png.h"
#include "client/export/report_html.h"
#include "client/export/svg_pattern.h"

namespace modalfold::cli {
namespace {

constexpr int kFilmstripColumns = 5;
constexpr int kTileWidth = 320;
constexpr int kTileHeight = 240;

std::vector<double> coefficients(const std::vector<StepRecord>& steps) {
  std::vector<double> values;
  for (const StepRecord& step : steps) values.push_back(step.coefficient);
  return values;
}

template <class Field>
std::vector<double> column(const std::vector<StepRecord>& steps, Field field) {
  std::vector<double> values;
  for (const StepRecord& step : steps) values.push_back(field(step));
  return values;
}

Image comparison_plot(const ModeRun& run) {
  const auto energy = [](const StepRecord& s) { return s.energy.total(); };
  const auto strain = [](const StepRecord& s) { return s.max_in_plane_strain; };
  PlotSpec spec;
  spec.title = fmt::format("Mode {}: strain-space vs linear extrapolation", run.mode);
  spec.x_label = "modal coefficient c";
  spec.y_label = "energy [J]";
  spec.y_right_label = "max in-plane strain";
  spec.log_y = true;
  spec.log_y_right = true;
  spec.series.push_back({"energy, strain-space", coefficients(run.strain_steps),
                         column(run.strain_steps, energy), false, true, false});
  spec.series.push_back({"energy, linear", coefficients(run.linear_steps),
                         column(run.linear_steps, energy), true, true, false});
  spec.series.push_back({"strain, strain-space", coefficients(run.strain_steps),
                         column(run.strain_steps, strain), false, true, true});
  spec.series.push_back({"strain, linear", coefficients(run.linear_steps),
                         column(run.linear_steps, strain), true, true, true});
  return plot_lines(spec);
}

std::vector<std::string> table_row(const StepRecord& step, const StepRecord* linear) {
  return {std::to_string(step.step),
          fmt::format("{:.4g}", step.coefficient),
          fmt::format("{:.1f}", step.max_fold_angle_deg),
          step.aimed_fold_angle_deg > 0 ? fmt::format("{:.1f}", step.aimed_fold_angle_deg)
                                        : std::string("-"),
          fmt::format("{:.4g}", step.energy.total()),
          fmt::format("{:.3g}", step.max_in_plane_strain),
          linear ? fmt::format("{:.3g}", linear->max_in_plane_strain) : std::string("-"),
          std::to_string(step.newton_iterations),
          step.converged ? "yes" : "no",
          step.stable ? "yes" : "no"};
}

template <class Field>
double max_of(const std::vector<StepRecord>& steps, Field field) {
  double value = 0.0;
  for (const StepRecord& step : steps) value = std::max(value, field(step));
  return value;
}

}  // namespace

Status write_mode_files(const std::filesystem::path& mode_dir, const ModeRun& run) {
  MODALFOLD_RETURN_IF_ERROR(write_png(comparison_plot(run), (mode_dir / "plot.png").string()));
  const FoldingSequence& sequence = run.sequence;
  if (sequence.frames.empty()) return Status::ok_status();
  RenderOptions render;
  render.width = kTileWidth;
  render.height = kTileHeight;
  const int columns = std::min<int>(kFilmstripColumns, static_cast<int>(sequence.frames.size()));
  MODALFOLD_RETURN_IF_ERROR(write_png(render_filmstrip(sequence, columns, render),
                                      (mode_dir / "filmstrip.png").string()));
  MODALFOLD_RETURN_IF_ERROR(write_glb(sequence, (mode_dir / "sequence.glb").string()));
  const int last = static_cast<int>(sequence.frames.size()) - 1;
  MODALFOLD_RETURN_IF_ERROR(write_fold(sequence, (mode_dir / "sequence.fold").string(), last));
  MODALFOLD_RETURN_IF_ERROR(
      write_fold_pattern_svg(sequence, last, (mode_dir / "pattern.svg").string()));
  return Status::ok_status();
}

Status write_run_report(const std::filesystem::path& out_dir, const std::string& title,
                        const std::string& summary, const std::vector<ModeRun>& runs) {
  ReportSpec spec;
  spec.title = title;
  spec.summary = summary;
  for (const ModeRun& run : runs) {
    ReportSection section;
    section.title = fmt::format(
        "Mode {} (eigenvalue {:.6g}): fold angle asked {:.1f} degrees ({}), reached {:.1f}{}",
        run.mode, run.eigenvalue, run.fold_angle_asked_deg,
        run.linearised ? "linearised" : "measured", run.fold_angle_reached_deg(),
        run.failure.empty() ? "" : " - stopped early: " + run.failure);
    const std::string folder = run.folder();
    if (!run.sequence.frames.empty()) {
      section.filmstrip_image = folder + "/filmstrip.png";
      section.sequence = &run.sequence;
    }
    section.plot_image = folder + "/plot.png";
    section.steps_csv = folder + "/steps.csv";
    section.table_header = {"step",       "coefficient", "fold angle [deg]",  "aimed [deg]",
                            "energy [J]", "max strain",  "linear max strain", "Newton",
                            "converged",  "stable"};
    for (std::size_t i = 0; i < run.strain_steps.size(); ++i) {
      const StepRecord* linear = i < run.linear_steps.size() ? &run.linear_steps[i] : nullptr;
      section.table_rows.push_back(table_row(run.strain_steps[i], linear));
    }
    spec.sections.push_back(std::move(section));
  }
  return write_report_html(spec, (out_dir / "report.html").string());
}

Status write_json_file(const std::filesystem::path& path, const nlohmann::ordered_json& json) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return invalid_argument("'" + path.string() + "': cannot create");
  out << json.dump(2) << '\n';
  if (!out) return {StatusCode::kResourceExhausted, "'" + path.string() + "': write failed"};
  return Status::ok_status();
}

std::string run_summary_table(const std::vector<ModeRun>& runs) {
  std::string table =
      fmt::format("{:>5} {:>14} {:>10} {:>12} {:>12} {:>12} {:>7} {:>9}\n", "mode", "eigenvalue",
                  "asked[deg]", "reached[deg]", "max strain", "linear", "newton", "converged");
  for (const ModeRun& run : runs) {
    const bool converged = run.failure.empty() && run.strain_summary.completed &&
                           std::all_of(run.strain_steps.begin(), run.strain_steps.end(),
                                       [](const StepRecord& s) { return s.converged; });
    table += fmt::format(
        "{:>5} {:>14.6g} {:>10} {:>12.1f} {:>12.4g} {:>12.4g} {:>7} {:>9}\n", run.mode,
        run.eigenvalue,
        fmt::format("{:.1f}{}", run.fold_angle_asked_deg, run.linearised ? "L" : ""),
        run.fold_angle_reached_deg(),
        max_of(run.strain_steps, [](const StepRecord& s) { return s.max_in_plane_strain; }),
        max_of(run.linear_steps, [](const StepRecord& s) { return s.max_in_plane_strain; }),
        run.strain_summary.total_newton_iterations, converged ? "yes" : "NO");
  }
  return table;
}

}  // namespace modalfold::cli
