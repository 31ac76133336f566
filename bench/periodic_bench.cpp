/// Periodic-cell benchmark (issue 5): modes and a 10-step strain-space extrapolation of a
/// periodic 20×20 cell against the 40×40 sheet it tiles 2×2 — once with the same periodic
/// conditions (the same physics: the cell's modes are among the tiled sheet's) and, for the
/// modes only, as a free sheet (what one would analyse without the boundary conditions; its
/// folds are a different problem — its first mode is the twist — so no fold time is compared).
/// The cell folds twice: with the lattice fixed at rest and free (boundary.periodic.free_lattice),
/// where the tessellation may contract as it folds.
/// Times on this machine, minimum of a few repetitions; compare ratios within one run (it may
/// be loaded).
/// Prints a markdown table.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>
#include <string>

#include "bench/bench_timing.h"
#include "core/folding/extrapolation.h"
#include "core/mesh/mesh_generators.h"
#include "core/model/sheet.h"
#include "core/modes/linear_modes.h"

using namespace modalfold;

namespace {

constexpr int kRepetitions = 2;
constexpr double kCellSize = 0.1;  ///< [m]
constexpr int kCellFaces = 20;     ///< quads per side of the cell
constexpr int kModeCount = 20;     ///< eigenpairs asked, rigid ones included
constexpr int kSteps = 10;
constexpr double kFoldAngleDeg = 60.0;
/// Two eigenvalues are the same mode when this close (relative), as in the periodic tests.
constexpr double kSameEigenvalue = 1e-6;

double seconds(const std::function<void()>& f) { return bench::fastest_of(f, kRepetitions); }

Sheet square_sheet(double size, int cells, bool periodic, bool free_lattice = false) {
  SheetSpec spec;
  spec.mesh =
      std::move(rectangle_sheet(size, size, cells, cells, TriangulationPattern::kUniform)).value();
  spec.material = IsotropicMaterial{4e6, 0.2, 1e-3, 500.0};
  spec.bending = BendingModel::kHinge;
  if (periodic) {
    PeriodicBoundary lattice;
    lattice.lattice_vector_0 = {size, 0, 0};
    lattice.lattice_vector_1 = {0, size, 0};
    lattice.free_lattice = free_lattice;
    spec.boundary.periodic = lattice;
  }
  return std::move(Sheet::create(std::move(spec))).value();
}

LinearModes modes_of(const Sheet& sheet) {
  ModeOptions options;
  options.count = kModeCount;
  return std::move(compute_linear_modes(sheet, options)).value();
}

struct Row {
  std::string name;
  int vertices = 0;
  int unknowns = 0;
  int mode = 0;
  double eigenvalue = 0.0;
  double modes_seconds = 0.0;
  double fold_seconds = 0.0;
  int newton_iterations = 0;
  double fold_angle = 0.0;
  double bending_energy_per_area = 0.0;
};

Row measure(const std::string& name, const Sheet& sheet, double area,
            const std::function<int(const LinearModes&)>& pick, bool fold = true) {
  Row row;
  row.name = name;
  row.vertices = sheet.vertex_count();
  row.unknowns = sheet.solver_dofs().free_count();
  LinearModes modes;
  row.modes_seconds = seconds([&] { modes = modes_of(sheet); });
  row.mode = pick(modes);
  std::fprintf(stderr, "%s: %d unknowns, modes %.3f s, folding mode %d\n", name.c_str(),
               row.unknowns, row.modes_seconds, row.mode);
  row.eigenvalue = modes.eigenvalues[row.mode];
  if (!fold) return row;
  ExtrapolationRequest request;
  request.modes = {{row.mode, 1.0}};
  request.max_linearised_fold_angle_deg = kFoldAngleDeg;
  request.steps = kSteps;
  request.keep_positions = false;
  ExtrapolationCallbacks progress;
  progress.on_step = [&](const StepRecord& step) {
    std::fprintf(stderr, "  step %d: %.1f deg, %d Newton iterations\n", step.step,
                 step.max_fold_angle_deg, step.newton_iterations);
    return true;
  };
  std::optional<ExtrapolationResult> result;
  row.fold_seconds =
      seconds([&] { result = std::move(extrapolate(sheet, modes, request, progress)).value(); });
  if (!result->completed)
    std::fprintf(stderr, "%s: %s\n", name.c_str(), result->failure.to_string().c_str());
  std::fprintf(stderr, "%s: fold %.3f s\n", name.c_str(), row.fold_seconds);
  row.newton_iterations = result->total_newton_iterations;
  if (result->steps.empty()) return row;
  row.fold_angle = result->steps.back().max_fold_angle_deg;
  row.bending_energy_per_area = result->steps.back().energy.bending / area;
  return row;
}

}  // namespace

int main() {
  const Sheet cell = square_sheet(kCellSize, kCellFaces, true);
  const Sheet tiled = square_sheet(2 * kCellSize, 2 * kCellFaces, true);
  const Sheet free_sheet = square_sheet(2 * kCellSize, 2 * kCellFaces, false);
  const double cell_area = kCellSize * kCellSize;

  const Row cell_row = measure("periodic cell 20×20", cell, cell_area,
                               [](const LinearModes& m) { return m.rigid_mode_count; });
  const Sheet free_cell = square_sheet(kCellSize, kCellFaces, true, true);
  const Row free_cell_row = measure("periodic cell 20×20, free lattice", free_cell, cell_area,
                                    [](const LinearModes& m) { return m.rigid_mode_count; });
  // The tiled sheet folds the cell's mode: the first of its modes with the same eigenvalue.
  const Row tiled_row =
      measure("periodic sheet 40×40 (2×2 cells)", tiled, 4 * cell_area, [&](const LinearModes& m) {
        for (int j = m.rigid_mode_count; j < m.eigenvalues.size(); ++j) {
          if (std::abs(m.eigenvalues[j] / cell_row.eigenvalue - 1.0) <= kSameEigenvalue) return j;
        }
        std::fprintf(stderr, "the cell's mode is not among the tiled sheet's first %d\n",
                     kModeCount);
        return m.rigid_mode_count;
      });
  const Row free_row = measure(
      "free sheet 40×40", free_sheet, 4 * cell_area,
      [](const LinearModes& m) { return m.rigid_mode_count; }, false);

  std::printf(
      "| sheet | vertices | unknowns | mode | eigenvalue [1/s²] | modes (%d) [s] | %d-step fold to "
      "%.0f° [s] | "
      "Newton its | fold reached [°] | bending energy / area [J/m²] |\n",
      kModeCount, kSteps, kFoldAngleDeg);
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Row& r : {cell_row, free_cell_row, tiled_row}) {
    std::printf("| %s | %d | %d | %d | %.6g | %.3f | %.3f | %d | %.2f | %.6g |\n", r.name.c_str(),
                r.vertices, r.unknowns, r.mode, r.eigenvalue, r.modes_seconds, r.fold_seconds,
                r.newton_iterations, r.fold_angle, r.bending_energy_per_area);
  }
  std::printf("| %s | %d | %d | — | — | %.3f | — | — | — | — |\n", free_row.name.c_str(),
              free_row.vertices, free_row.unknowns, free_row.modes_seconds);
  std::printf("\ncell / periodic 40×40: modes %.2f, fold %.2f; cell / free 40×40: modes %.2f\n",
              cell_row.modes_seconds / tiled_row.modes_seconds,
              cell_row.fold_seconds / tiled_row.fold_seconds,
              cell_row.modes_seconds / free_row.modes_seconds);
  std::printf("free / fixed lattice (cell): fold reached %.2f, Newton its %.2f, fold time %.2f\n",
              free_cell_row.fold_angle / cell_row.fold_angle,
              static_cast<double>(free_cell_row.newton_iterations) / cell_row.newton_iterations,
              free_cell_row.fold_seconds / cell_row.fold_seconds);
  return 0;
}
