#include "bench/tradeoff/tradeoff_cases.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>

#include "bench/bench_timing.h"
#include "core/folding/extrapolation.h"
#include "core/mesh/mesh_generators.h"
#include "core/model/sheet.h"
#include "core/model/sheet_assembler.h"
#include "core/modes/linear_modes.h"
#include "core/modes/strain_space_mode.h"
#include "core/solve/sparse_cholesky.h"
#include "core/solve/static_solver.h"
#include "scene/solver_settings.h"

namespace modalfold::bench {
namespace {

/// Modes computed for case (b): enough for kFoldMode (the strain-space mode of a linear mode
/// does not depend on how many others were computed).
constexpr int kFoldCaseModeCount = kFoldMode + 2;
/// Block timings repeat a call until this long has passed, to average out timer resolution.
constexpr double kMinBlockSeconds = 0.3;
/// The bent state of the block timings: z = kBendCurvature x² [1/m], a smooth non-equilibrium
/// shape on which every element's Hessian is non-trivial.
constexpr double kBendCurvature = 0.3;

/// Short runs are repeated (at most kMaxRepeats times, while their total stays under
/// kRepeatBudgetSeconds) and the fastest counts: on a loaded machine one-off stalls dominate
/// sub-second timings. Runs are deterministic, so the last run's result is every run's.
constexpr int kMaxRepeats = 5;
constexpr double kRepeatBudgetSeconds = 1.0;

enum class Support { kFree, kSimple };

StatusOr<Sheet> square_sheet(int resolution, BendingModel bending,
                             Support support = Support::kFree) {
  auto mesh = rectangle_sheet(kSheetSize, kSheetSize, resolution, resolution,
                              TriangulationPattern::kUniform);
  if (!mesh.ok()) return mesh.status();
  SheetSpec spec;
  spec.mesh = std::move(mesh).value();
  spec.bending = bending;  // the paper's isotropic material (IsotropicMaterial defaults)
  if (support == Support::kSimple) spec.boundary = simple_support(spec.mesh);
  return Sheet::create(std::move(spec));
}

scene::QualitySettings quality_of(v1::Quality quality) {
  v1::SolverSettings settings;
  settings.set_quality(quality);
  return scene::resolve_quality(settings);
}

struct RunTime {
  double cpu = std::numeric_limits<double>::infinity();  ///< process CPU seconds
  double wall = 0.0;                                     ///< wall seconds of the same run
};

/// The fastest run by process CPU time (bench_timing.h: the load-robust clock), with its
/// wall time.
RunTime fastest_of(const std::function<void()>& run) {
  RunTime fastest;
  double total = 0.0;
  for (int i = 0; i < kMaxRepeats && total < kRepeatBudgetSeconds; ++i) {
    const double start = process_cpu_seconds();
    const auto wall_start = std::chrono::steady_clock::now();
    run();
    const double seconds = process_cpu_seconds() - start;
    if (seconds < fastest.cpu) {
      fastest = {
          seconds,
          std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count()};
    }
    total += seconds;
  }
  return fastest;
}

CaseOutput failure(const Status& status) { return CaseOutput{false, status.to_string(), {}}; }

void append(std::vector<double>& out, const Eigen::Ref<const Eigen::VectorXd>& v) {
  out.insert(out.end(), v.data(), v.data() + v.size());
}

// Wire layouts (all doubles): modes [CPU seconds, rigid, restarts, n3, eigenvalues
// (kModeCount), vectors column-major, wall seconds]; fold [CPU seconds, completed,
// iterations, steps, strain, angle, n3, positions, wall seconds]; blocks [assembly,
// factorization, newton_iteration].
struct TimedModes {
  Sheet sheet;
  LinearModes modes;
  RunTime time;
};

/// The kModeCount smallest modes with the preset's eigen-solver settings, timed.
StatusOr<TimedModes> timed_modes(const CaseKey& key, Support support) {
  auto sheet = square_sheet(key.resolution, key.bending, support);
  if (!sheet.ok()) return sheet.status();
  ModeOptions options = quality_of(key.quality).modes;
  options.count = kModeCount;
  std::optional<StatusOr<LinearModes>> result;
  const RunTime time = fastest_of([&] { result.emplace(compute_linear_modes(*sheet, options)); });
  if (!result->ok()) return result->status();
  return TimedModes{std::move(sheet).value(), std::move(*result).value(), time};
}

CaseOutput modes_job(const CaseKey& key) {
  const auto run = timed_modes(key, Support::kFree);
  if (!run.ok()) return failure(run.status());
  const LinearModes& modes = run->modes;
  std::vector<double> out{run->time.cpu, static_cast<double>(modes.rigid_mode_count),
                          static_cast<double>(modes.restarts),
                          static_cast<double>(modes.vectors.rows())};
  append(out, modes.eigenvalues);
  append(out, Eigen::Map<const Eigen::VectorXd>(modes.vectors.data(), modes.vectors.size()));
  out.push_back(run->time.wall);
  return CaseOutput{true, {}, std::move(out)};
}

/// sqrt(uᵀ M u) of mode kFoldMode: the discrete L2 norm, the same for one shape on every mesh
/// (the modes' Euclidean norm 1 is not: it spreads over ever more vertices).
double fold_mode_mass_norm(const Sheet& sheet, const LinearModes& modes) {
  const Eigen::VectorXd u = modes.vectors.col(kFoldMode);
  return std::sqrt(u.dot(sheet.lumped_mass().cwiseProduct(u)));
}

struct FoldSheet {
  Sheet sheet;
  LinearModes modes;
};

StatusOr<FoldSheet> fold_sheet(int resolution, BendingModel bending,
                               const ModeOptions& mode_options) {
  auto sheet = square_sheet(resolution, bending);
  if (!sheet.ok()) return sheet.status();
  auto modes = compute_linear_modes(*sheet, mode_options);
  if (!modes.ok()) return modes.status();
  return FoldSheet{std::move(sheet).value(), std::move(modes).value()};
}

/// The mass-norm amplitude of the fold's end (kFoldTargetResolution).
StatusOr<double> fold_target_amplitude(BendingModel bending, const ModeOptions& mode_options) {
  auto coarse = fold_sheet(kFoldTargetResolution, bending, mode_options);
  if (!coarse.ok()) return coarse.status();
  const Eigen::VectorXd rate =
      hinge_angle_rate(coarse->sheet, coarse->modes.vectors.col(kFoldMode));
  const double coefficient =
      kFoldAngleDeg * (std::numbers::pi / 180.0) / rate.cwiseAbs().maxCoeff();
  return coefficient * fold_mode_mass_norm(coarse->sheet, coarse->modes);
}

CaseOutput fold_job(const CaseKey& key) {
  const scene::QualitySettings quality = quality_of(key.quality);
  ModeOptions mode_options = quality.modes;
  mode_options.count = kFoldCaseModeCount;
  const StatusOr<double> amplitude = fold_target_amplitude(key.bending, mode_options);
  if (!amplitude.ok()) return failure(amplitude.status());
  auto fold = fold_sheet(key.resolution, key.bending, mode_options);
  if (!fold.ok()) return failure(fold.status());
  const Sheet& sheet = fold->sheet;
  const LinearModes& modes = fold->modes;
  ExtrapolationRequest request;
  scene::apply_quality(quality, request);
  request.modes = {{kFoldMode, 1.0}};
  request.max_coefficient = *amplitude / fold_mode_mass_norm(sheet, modes);
  request.contact.activation_distance = contact_fraction_of(key) * sheet.mean_edge_length();
  std::optional<StatusOr<ExtrapolationResult>> run;
  const RunTime time = fastest_of([&] { run.emplace(extrapolate(sheet, modes, request)); });
  const StatusOr<ExtrapolationResult>& result = *run;
  if (!result.ok()) return failure(result.status());
  if (result->steps.empty()) return failure(result->failure);
  const StepRecord& last = result->steps.back();
  std::vector<double> out{time.cpu,
                          result->completed ? 1.0 : 0.0,
                          static_cast<double>(result->total_newton_iterations),
                          static_cast<double>(result->steps.size()),
                          last.max_in_plane_strain,
                          last.max_fold_angle_deg,
                          static_cast<double>(last.positions.size())};
  append(out, last.positions);
  out.push_back(time.wall);
  return CaseOutput{true, {}, std::move(out)};
}

// [seconds, rigid, max splitting, relative errors (kPlateModes), MACs (kPlateModes)]
CaseOutput plate_job(const CaseKey& key) {
  const auto run = timed_modes(key, Support::kSimple);
  if (!run.ok()) return failure(run.status());
  const LinearModes& modes = run->modes;
  if (kModeCount - modes.rigid_mode_count < kPlateModes) {
    return failure(numerical_failure(
        fmt::format("simply supported sheet: {} rigid modes leave fewer than {} flexible",
                    modes.rigid_mode_count, kPlateModes)));
  }
  const PlateComparison plate =
      compare_with_plate(run->sheet.mesh(), modes.eigenvalues, modes.vectors,
                         modes.rigid_mode_count, plate_reference());
  std::vector<double> out{run->time.cpu, static_cast<double>(modes.rigid_mode_count),
                          plate.max_splitting()};
  append(out, plate.relative_error);
  append(out, plate.subspace_mac);
  return CaseOutput{true, {}, std::move(out)};
}

CaseOutput blocks_job(int resolution, BendingModel bending) {
  auto sheet = square_sheet(resolution, bending);
  if (!sheet.ok()) return failure(sheet.status());
  Eigen::VectorXd bent = sheet->reference_positions();
  for (int v = 0; v < sheet->vertex_count(); ++v) {
    bent[3 * v + 2] = kBendCurvature * bent[3 * v] * bent[3 * v];
  }
  const Eigen::VectorXd& rest = sheet->reference_rest_strains();
  const NewtonOptions balanced = quality_of(v1::QUALITY_BALANCED).newton;
  SheetAssembler assembler(*sheet, sheet->solver_dofs(), {balanced.threads, balanced.projection});
  Evaluation e;
  const double assembly = cpu_seconds_per_call(
      [&] { assembler.evaluate(bent, rest, true, true, e); }, kMinBlockSeconds);
  assembler.evaluate(sheet->reference_positions(), rest, true, true, e);
  SparseCholesky cholesky;
  cholesky.analyze(e.hessian);
  if (!cholesky.factorize(e.hessian)) {
    return failure(numerical_failure("rest-state Hessian not positive definite"));
  }
  const double factorization =
      cpu_seconds_per_call([&] { cholesky.factorize(e.hessian); }, kMinBlockSeconds);
  NewtonOptions one = balanced;
  one.max_iterations = 1;
  one.tolerance = 0.0;  // never converged before the iteration, so exactly one runs
  StaticSolver solver(*sheet, one);
  const double newton_iteration =
      cpu_seconds_per_call([&] { solver.solve(bent, rest); }, kMinBlockSeconds);
  return CaseOutput{true, {}, {assembly, factorization, newton_iteration}};
}

Eigen::Map<const Eigen::VectorXd> slice(const std::vector<double>& v, size_t begin, size_t size) {
  return {v.data() + begin, static_cast<Eigen::Index>(size)};
}

}  // namespace

std::string bending_name(BendingModel bending) {
  return bending == BendingModel::kHinge ? "hinge" : "shape_operator";
}

std::string quality_name(v1::Quality quality) {
  switch (quality) {
    case v1::QUALITY_DRAFT:
      return "draft";
    case v1::QUALITY_PRECISE:
      return "precise";
    default:
      return "balanced";
  }
}

ModesCase run_modes_case(const CaseKey& key) {
  const ForkedRun run = run_forked([&] { return modes_job(key); });
  ModesCase out;
  out.peak_mib = run.peak_mib;
  out.error = run.output.error;
  if (!run.output.ok) return out;
  const std::vector<double>& v = run.output.values;
  out.seconds = v[0];
  out.rigid_count = static_cast<int>(v[1]);
  out.restarts = static_cast<int>(v[2]);
  const auto n3 = static_cast<Eigen::Index>(v[3]);
  out.eigenvalues = slice(v, 4, kModeCount);
  out.vectors = Eigen::Map<const Eigen::MatrixXd>(v.data() + 4 + kModeCount, n3, kModeCount);
  out.wall_seconds = v.back();
  out.ok = true;
  return out;
}

FoldCase run_fold_case(const CaseKey& key) {
  const ForkedRun run = run_forked([&] { return fold_job(key); });
  FoldCase out;
  out.peak_mib = run.peak_mib;
  out.error = run.output.error;
  if (!run.output.ok) return out;
  const std::vector<double>& v = run.output.values;
  out.seconds = v[0];
  out.completed = v[1] != 0.0;
  out.newton_iterations = static_cast<int>(v[2]);
  out.steps = static_cast<int>(v[3]);
  out.max_in_plane_strain = v[4];
  out.max_fold_angle_deg = v[5];
  out.positions = slice(v, 7, static_cast<size_t>(v[6]));
  out.wall_seconds = v.back();
  out.ok = true;
  return out;
}

double contact_fraction_of(const CaseKey& key) {
  return key.contact_activation_fraction > 0 ? key.contact_activation_fraction
                                             : quality_of(key.quality).contact_activation_fraction;
}

std::vector<PlateMode> plate_reference() {
  return simply_supported_plate_modes(kSheetSize, kSheetSize, IsotropicMaterial{}, kPlateModes);
}

PlateCase run_plate_case(const CaseKey& key) {
  const ForkedRun run = run_forked([&] { return plate_job(key); });
  PlateCase out;
  out.error = run.output.error;
  if (!run.output.ok) return out;
  const std::vector<double>& v = run.output.values;
  out.seconds = v[0];
  out.rigid_count = static_cast<int>(v[1]);
  out.max_pair_splitting = v[2];
  out.relative_error = slice(v, 3, kPlateModes);
  out.subspace_mac = slice(v, 3 + kPlateModes, kPlateModes);
  out.ok = true;
  return out;
}

BlockTimes run_block_times(int resolution, BendingModel bending) {
  const ForkedRun run = run_forked([&] { return blocks_job(resolution, bending); });
  BlockTimes out;
  out.error = run.output.error;
  if (!run.output.ok) return out;
  out.assembly = run.output.values[0];
  out.factorization = run.output.values[1];
  out.newton_iteration = run.output.values[2];
  out.ok = true;
  return out;
}

}  // namespace modalfold::bench
