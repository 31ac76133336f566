/// Inverse-design benchmark (docs/model.md#inverse-design): fit the 20×20 sheet into a sphere with
/// 4 strain-space modes, with and without the rigid parameters. The sphere is the bounding sphere
/// (radius +1 %) of a known 4-mode fold, so the answer is reachable. Prints a markdown table (times
/// on this machine; it may be loaded).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>

#include "core/design/design_job.h"
#include "core/design/design_problem.h"
#include "core/design/rigid_transform.h"
#include "core/mesh/mesh_io.h"
#include "core/mesh/mesh_validation.h"
#include "core/model/sheet.h"
#include "core/modes/linear_modes.h"
#include "core/solve/static_solver.h"

using namespace modalfold;

namespace {

constexpr int kModes = 4;
/// Largest fold (rad) each mode contributes to the known shape.
constexpr double kKnownFold[kModes] = {0.9, 0.6, 0.4, 0.3};
/// Continuation steps for the known fold.
constexpr int kFoldSteps = 8;
/// Where the rigid case's sphere sits relative to the known fold's [m] (sheet is 0.2 m).
const Eigen::Vector3d kSphereShift(0.05, -0.03, 0.08);

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

int fail(const Status& status) {
  std::fprintf(stderr, "design_bench: %s\n", status.to_string().c_str());
  return 1;
}

}  // namespace

int main() {
  auto mesh = read_mesh(std::string(MODALFOLD_EXAMPLES_DIR) + "/meshes/square20x20.obj");
  if (!mesh.ok()) return fail(mesh.status());
  if (auto report = validate_mesh(*mesh); !report.ok()) return fail(report.status());
  SheetSpec spec;
  spec.mesh = *mesh;
  spec.material = IsotropicMaterial{4e6, 0.2, 1e-3, 500.0};
  auto sheet = Sheet::create(spec);
  if (!sheet.ok()) return fail(sheet.status());

  auto start = std::chrono::steady_clock::now();
  ModeOptions mode_options;
  mode_options.count = 6 + kModes + 2;
  auto modes = compute_linear_modes(*sheet, mode_options);
  if (!modes.ok()) return fail(modes.status());
  const double mode_seconds = seconds_since(start);

  DesignOptions base;
  for (int i = 0; i < kModes; ++i) base.modes.push_back(modes->rigid_mode_count + i);

  // The known fold, by continuation with StaticSolver.
  DesignProblem probe(*sheet, *modes, base);
  Eigen::VectorXd known(kModes);
  for (int i = 0; i < kModes; ++i) known[i] = kKnownFold[i] / probe.fold_rate(i);
  StaticSolver solver(*sheet, base.newton);
  Eigen::VectorXd x = sheet->reference_positions();
  for (int k = 1; k <= kFoldSteps; ++k) {
    const SolveResult solved =
        solver.solve(x, probe.rest_strains(known * (static_cast<double>(k) / kFoldSteps)));
    if (!solved.converged())
      return fail(numerical_failure("known fold: step " + std::to_string(k) + " " +
                                    solve_status_name(solved.status)));
    x = solved.positions;
  }
  SphereObjective sphere;
  sphere.center = vertex_centroid(x);
  for (Eigen::Index v = 0; v < x.size() / 3; ++v)
    sphere.radius = std::max(sphere.radius, (x.segment<3>(3 * v) - sphere.center).norm());
  sphere.radius *= 1.01;

  std::printf(
      "Inverse design, square20x20.obj (%d vertices, %d hinges), %d modes (%d..%d); modes took "
      "%.2f s\n\n",
      sheet->vertex_count(), sheet->strain_count(), kModes, base.modes.front(), base.modes.back(),
      mode_seconds);
  std::printf(
      "| case | penalty | iterations | equilibrium solves | failed solves | Newton iterations | "
      "objective / initial | inside | time [s] |\n");
  std::printf("|---|---|---:|---:|---:|---:|---:|---:|---:|\n");
  struct Case {
    const char* name;
    bool rigid;
    SpherePenalty penalty;
  };
  for (const Case& c :
       {Case{"sphere", false, SpherePenalty::kSmooth}, Case{"sphere", false, SpherePenalty::kPaper},
        Case{"sphere + rigid", true, SpherePenalty::kSmooth}}) {
    DesignOptions options = base;
    options.rigid_parameters = c.rigid;
    options.sphere = sphere;
    options.sphere->penalty = c.penalty;
    if (c.rigid) options.sphere->center += kSphereShift;  // the placement has to do its part
    start = std::chrono::steady_clock::now();
    auto outcome = run_design(*sheet, *modes, options);
    const double seconds = seconds_since(start);
    if (!outcome.ok()) return fail(outcome.status());
    std::printf("| %s | %s | %d | %d | %d | %d | %.1e | %.3f | %.2f |\n", c.name,
                c.penalty == SpherePenalty::kSmooth ? "smooth" : "paper", outcome->iterations,
                outcome->equilibrium_solves, outcome->failed_equilibria, outcome->newton_iterations,
                outcome->objective / outcome->initial_objective, outcome->inside_fraction, seconds);
    std::fflush(stdout);
    if (outcome->stop_reason != "objective_tolerance")
      std::printf("  (stopped: %s)\n", outcome->stop_reason.c_str());
  }
  return 0;
}
