/// The memory estimates admission control checks: monotone where the allocations grow, a
/// bound of the real Hessian pattern, and not below the peak a real computation reaches
/// (RSS measured in a child process, so that nothing else this test allocated counts).

#include "server/memory_estimate.h"

#include <gtest/gtest.h>
#include <malloc.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <numbers>
#include <string>

#include "core/folding/extrapolation.h"
#include "core/model/sheet_assembler.h"
#include "core/solve/sparse_cholesky.h"
#include "core/solve/static_solver.h"
#include "tests/support/sheets.h"

namespace modalfold::server {
namespace {

constexpr std::int64_t kMebibyte = std::int64_t{1} << 20;

SheetSize square(int cells) {
  const std::int64_t vertices = std::int64_t{cells + 1} * (cells + 1);
  return SheetSize{vertices, 2 * std::int64_t{cells} * cells, 3 * vertices, false, true};
}

ModeOptions modes(int count, int threads = 1, int krylov = 0) {
  ModeOptions options;
  options.count = count;
  options.threads = threads;
  options.krylov_size = krylov;
  return options;
}

TEST(MemoryEstimate, GrowsWithSizeModesThreadsAndKrylov) {
  for (int cells : {10, 40, 100}) {
    EXPECT_LT(mode_solve_bytes(square(cells), modes(20)),
              mode_solve_bytes(square(2 * cells), modes(20)));
    EXPECT_LT(mode_solve_bytes(square(cells), modes(20)),
              mode_solve_bytes(square(cells), modes(40)));
    EXPECT_LT(mode_solve_bytes(square(cells), modes(20)),
              mode_solve_bytes(square(cells), modes(20, 8)));
    EXPECT_LT(mode_solve_bytes(square(cells), modes(20)),
              mode_solve_bytes(square(cells), modes(20, 1, 200)));
  }
  // The cases of the issue: 1024 threads on a 100×100 sheet cost gigabytes (one Hessian per
  // thread), 15000 modes of a 70×70 sheet or a 100000-vector Krylov basis even more.
  EXPECT_GT(mode_solve_bytes(square(100), modes(10, 1024)), 8 * (std::int64_t{1} << 30));
  EXPECT_GT(mode_solve_bytes(square(70), modes(15000)), 2 * (std::int64_t{1} << 30));
  EXPECT_GT(mode_solve_bytes(square(70), modes(20, 1, 100000)), std::int64_t{1} << 30);
  // ...while a 320×320 sheet's 20 modes fit a 2 GiB budget.
  EXPECT_LT(mode_solve_bytes(square(320), modes(20)), 2 * (std::int64_t{1} << 30));
  EXPECT_LT(session_bytes(square(320).vertices, square(320).faces), 1024 * kMebibyte);

  ExtrapolationPlan plan;
  plan.mode_options = modes(20);
  plan.request.steps = 10;
  const std::int64_t without = extrapolation_bytes(square(40), plan, true);
  plan.request.keep_positions = true;
  plan.positions_every = 1;
  plan.request.steps = 1000;
  // A slow reader's buffer: every step's record, positions of at most the buffered steps.
  const std::int64_t buffered = extrapolation_stream_bytes(square(40), plan, 64);
  EXPECT_GT(extrapolation_bytes(square(40), plan, true) + buffered,
            without + 1000 * 24 * square(40).vertices);
  EXPECT_GE(buffered, 1000 * 100 + 64 * 24 * square(40).vertices);
  EXPECT_LT(buffered, 1000 * 1024 + 65 * 24 * square(40).vertices);
  plan.request.keep_positions = false;
  plan.positions_every = 0;
  plan.request.steps = 10;
  plan.request.contact.mode = ContactMode::kOff;
  plan.mode_options = modes(200);  // computing many modes first costs more than the fold
  EXPECT_GT(extrapolation_bytes(square(40), plan, false),
            extrapolation_bytes(square(40), plan, true));
}

TEST(MemoryEstimate, AnExtrapolationsContactAllowanceIsItsShareOfTheEstimate) {
  ExtrapolationPlan plan;
  plan.mode_options = modes(20);
  plan.request.contact.mode = ContactMode::kOff;
  const SheetSize size = square(80);
  const std::int64_t factor_only = extrapolation_state_allowance(size, plan, true);
  EXPECT_EQ(factor_only, equilibrium_state_bytes(size, false));
  plan.request.contact.mode = ContactMode::kAuto;
  const std::int64_t with_contact = extrapolation_state_allowance(size, plan, true);
  EXPECT_EQ(with_contact, equilibrium_state_bytes(size, true));
  EXPECT_GT(with_contact, factor_only + 16 * size.faces);  // contact's share, per face
  EXPECT_LT(with_contact, extrapolation_bytes(size, plan, true));
  // Modes computed first cost more than the fold here: the solves may use the difference.
  plan.mode_options = modes(2000);
  const std::int64_t modes_first = extrapolation_state_allowance(size, plan, false);
  EXPECT_GT(modes_first, with_contact);
  EXPECT_LT(modes_first, extrapolation_bytes(size, plan, false));
}

TEST(MemoryEstimate, BoundsTheAssemblersHessianPattern) {
  for (BendingModel bending : {BendingModel::kHinge, BendingModel::kShapeOperator}) {
    for (int cells : {4, 20}) {
      const Sheet sheet = modalfold::testing::make_sheet(
          modalfold::testing::square_mesh(cells), modalfold::testing::paper_material(), bending);
      const SheetAssembler assembler(sheet, sheet.mode_dofs());
      const std::int64_t actual = assembler.pattern().nonZeros();
      const std::int64_t bound = hessian_nonzeros(sheet_size(sheet));
      EXPECT_GE(bound, actual) << cells;
      EXPECT_LE(bound, 2 * actual) << cells;  // tight enough not to refuse what fits
    }
  }
}

TEST(MemoryEstimate, BoundsAnEquilibriumSolvesFactor) {
  // The whole pattern StaticSolver analyses (the solver's DOFs), analysed by the real
  // SparseCholesky. The model's coefficient is the largest measured from 10×10 to 560×560;
  // on these sizes the measured ones are 5.0–5.9, so the estimate is within 1.24× of the
  // factor: 1.5× leaves room for another CHOLMOD's ordering and fails a model twice too high.
  constexpr double kMaxOverestimate = 1.5;
  for (BendingModel bending : {BendingModel::kHinge, BendingModel::kShapeOperator}) {
    for (int cells : {20, 100}) {
      const Sheet sheet = modalfold::testing::make_sheet(
          modalfold::testing::square_mesh(cells), modalfold::testing::paper_material(), bending);
      const SheetAssembler assembler(sheet, sheet.solver_dofs());
      SparseCholesky cholesky;
      cholesky.analyze(assembler.pattern());
      const std::int64_t measured = cholesky.factor_values();
      const std::int64_t estimate = equilibrium_factor_nonzeros(sheet_size(sheet));
      RecordProperty("factor_values_" + std::to_string(static_cast<int>(bending)) + "_" +
                         std::to_string(cells),
                     std::to_string(measured));
      EXPECT_GE(estimate, measured) << cells;
      EXPECT_LE(static_cast<double>(estimate), kMaxOverestimate * static_cast<double>(measured))
          << cells;
    }
  }
}

std::int64_t status_kib(const std::string& field) {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(field + ":", 0) == 0) return std::stoll(line.substr(field.size() + 1));
  }
  return -1;
}

/// Peak resident memory `work` adds, measured in a forked child: after `setup`, the peak
/// (VmHWM) is reset to the current RSS, then `work` runs. -1 if it cannot be measured, or
/// when `work` fails: the child's gtest assertions do not reach this process, so `work`
/// reports a failure by _exit(1).
std::int64_t peak_growth_bytes(const std::function<void()>& setup,
                               const std::function<void()>& work) {
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) return -1;
  const pid_t pid = ::fork();
  if (pid == 0) {
    setup();
    // Heap the parent freed but kept resident (an earlier test's factor) would be reused
    // without raising the peak: give it back first.
    ::malloc_trim(0);
    std::ofstream("/proc/self/clear_refs") << "5";  // VmHWM := VmRSS
    const std::int64_t before = status_kib("VmHWM");
    work();
    const std::int64_t growth = (status_kib("VmHWM") - before) * 1024;
    (void)!::write(pipe_fds[1], &growth, sizeof growth);
    ::_exit(0);
  }
  ::close(pipe_fds[1]);
  std::int64_t growth = -1;
  if (::read(pipe_fds[0], &growth, sizeof growth) != sizeof growth) growth = -1;
  ::close(pipe_fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return growth;
}

TEST(MemoryEstimate, ModesOfA40x40SheetStayWithinTheEstimate) {
  for (int threads : {1, 2}) {
    std::unique_ptr<Sheet> sheet;
    const ModeOptions options = modes(20, threads);
    const std::int64_t growth = peak_growth_bytes(
        [&] {
          sheet = std::make_unique<Sheet>(
              modalfold::testing::make_sheet(modalfold::testing::square_mesh(40)));
        },
        [&] { ASSERT_TRUE(compute_linear_modes(*sheet, options).ok()); });
    ASSERT_GT(growth, 0) << "peak RSS not measurable";
    const Sheet reference = modalfold::testing::make_sheet(modalfold::testing::square_mesh(40));
    const std::int64_t estimate = mode_solve_bytes(sheet_size(reference), options);
    RecordProperty("peak_growth_bytes", std::to_string(growth));
    RecordProperty("estimate_bytes", std::to_string(estimate));
    EXPECT_GE(estimate, growth) << "threads " << threads;
    EXPECT_LE(estimate, 6 * growth + 16 * kMebibyte)
        << "threads " << threads << ", growth " << growth;
  }
}

/// A cells × cells square rolled onto a cylinder along y: a quarter turn across its width,
/// so that no block of its stiffness decouples and compute_linear_modes factors the whole.
TriangleMesh rolled_square(int cells) {
  constexpr double kTurn = 0.5 * std::numbers::pi;
  TriangleMesh mesh = modalfold::testing::square_mesh(cells);
  const double width = mesh.vertices.col(0).maxCoeff() - mesh.vertices.col(0).minCoeff();
  const double radius = width / kTurn;
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    const double angle = mesh.vertices(v, 0) / radius;
    mesh.vertices(v, 0) = radius * std::sin(angle);
    mesh.vertices(v, 2) = radius * (1 - std::cos(angle));
  }
  return mesh;
}

TEST(MemoryEstimate, TheModesOfARolledSheetFactorTheWholePatternAndStayWithinTheEstimate) {
  // Its modes do not split (one factorization of the whole pattern, which the flat sheet's
  // block model undercounts), the flat sheet's do; the estimate knows which. (Modes are
  // computed in the forked child only: libgomp's threads do not survive a fork.)
  constexpr int kCells = 60;
  const Sheet flat = modalfold::testing::make_sheet(modalfold::testing::square_mesh(kCells));
  const Sheet rolled = modalfold::testing::make_sheet(rolled_square(kCells));
  EXPECT_TRUE(sheet_size(flat).modes_decouple);
  EXPECT_FALSE(sheet_size(rolled).modes_decouple);
  const ModeOptions options = modes(20);
  SheetSize as_if_flat = sheet_size(rolled);
  as_if_flat.modes_decouple = true;
  EXPECT_GT(mode_solve_bytes(sheet_size(rolled), options), mode_solve_bytes(as_if_flat, options));

  std::unique_ptr<Sheet> sheet;
  const std::int64_t growth = peak_growth_bytes(
      [&] {
        sheet = std::make_unique<Sheet>(modalfold::testing::make_sheet(rolled_square(kCells)));
      },
      [&] {
        const auto result = compute_linear_modes(*sheet, options);
        if (!result.ok() || result->blocks != 1) ::_exit(1);  // the parent sees no growth
      });
  ASSERT_GT(growth, 0) << "peak RSS not measurable, or the modes failed or split";
  const std::int64_t estimate = mode_solve_bytes(sheet_size(rolled), options);
  RecordProperty("rolled_peak_growth_bytes", std::to_string(growth));
  RecordProperty("rolled_estimate_bytes", std::to_string(estimate));
  RecordProperty("rolled_flat_model_bytes", std::to_string(mode_solve_bytes(as_if_flat, options)));
  EXPECT_GE(estimate, growth);
  EXPECT_LE(estimate, 6 * growth + 16 * kMebibyte) << "growth " << growth;
}

/// Newton iterations of the equilibrium test: enough for full factorizations and shifted
/// retries, few enough to keep it under a second.
constexpr int kNewtonIterations = 4;

TEST(MemoryEstimate, AnEquilibriumSolveOfA60x60SheetStaysWithinTheEstimate) {
  constexpr int kCells = 60;
  for (int threads : {1, 2}) {
    std::unique_ptr<Sheet> sheet;
    Eigen::VectorXd start, rest;
    NewtonOptions options;
    options.threads = threads;
    // Bent along x toward rest angles of a further bend: every iteration assembles and factors.
    const auto bent = [&](double bend) {
      Eigen::VectorXd x = sheet->reference_positions();
      for (int v = 0; v < sheet->vertex_count(); ++v) x[3 * v + 2] = bend * x[3 * v] * x[3 * v];
      return x;
    };
    const std::int64_t growth = peak_growth_bytes(
        [&] {
          sheet = std::make_unique<Sheet>(
              modalfold::testing::make_sheet(modalfold::testing::square_mesh(kCells)));
          start = bent(2.0);
          rest = sheet->hinge_angles(bent(2.4));
        },
        [&] {
          StaticSolver solver(*sheet, options);
          const SolveResult result = solver.solve(start, rest, {}, kNewtonIterations);
          ASSERT_TRUE(result.positions.allFinite());
        });
    ASSERT_GT(growth, 0) << "peak RSS not measurable";
    const Sheet reference = modalfold::testing::make_sheet(modalfold::testing::square_mesh(kCells));
    const std::int64_t estimate = equilibrium_bytes(sheet_size(reference), threads, false);
    RecordProperty("peak_growth_bytes_" + std::to_string(threads), std::to_string(growth));
    RecordProperty("estimate_bytes_" + std::to_string(threads), std::to_string(estimate));
    EXPECT_GE(estimate, growth) << "threads " << threads;
    EXPECT_LE(estimate, 6 * growth + 16 * kMebibyte)
        << "threads " << threads << ", growth " << growth;
  }
}

/// The fold of issue #23's large-sheet row at a size a test affords: mode 6 off the flat
/// sheet with contact on, its first step a long Newton step whose swept contact search
/// spans the sheet (that search's pairs grew with the square of the mesh: 12 GiB at
/// 320x320). The curvature of a 320x320 sheet's 11.25° per 10 steps, on this one's edges.
constexpr int kFoldCells = 48;
constexpr int kFoldMode = 6;
constexpr double kFoldStepDegrees = 1.125 * 320 / kFoldCells;

TEST(MemoryEstimate, AFoldOffTheFlatSheetWithContactStaysWithinTheEstimate) {
  ExtrapolationPlan plan;
  plan.mode_options = modes(20);
  plan.request.modes = {{kFoldMode, 1.0}};
  plan.request.max_linearised_fold_angle_deg = kFoldStepDegrees;
  plan.request.steps = 1;
  plan.request.contact.mode = ContactMode::kOn;
  const Sheet reference =
      modalfold::testing::make_sheet(modalfold::testing::square_mesh(kFoldCells));
  // As the service runs it: what contact decides held against its share of the estimate,
  // which this fold (contact on throughout) must not run out of.
  plan.request.newton.memory_limit_bytes =
      extrapolation_state_allowance(sheet_size(reference), plan, false);
  std::unique_ptr<Sheet> sheet;
  const std::int64_t growth = peak_growth_bytes(
      [&] {
        sheet = std::make_unique<Sheet>(
            modalfold::testing::make_sheet(modalfold::testing::square_mesh(kFoldCells)));
      },
      [&] {
        const auto linear = compute_linear_modes(*sheet, plan.mode_options);
        if (!linear.ok()) ::_exit(1);
        const auto fold = extrapolate(*sheet, *linear, plan.request);
        if (!fold.ok() || !fold->completed) ::_exit(1);
      });
  ASSERT_GT(growth, 0) << "peak RSS not measurable, or the fold failed (or ran out of its "
                          "contact allowance)";
  const std::int64_t estimate = extrapolation_bytes(sheet_size(reference), plan, false);
  RecordProperty("fold_peak_growth_bytes", std::to_string(growth));
  RecordProperty("fold_estimate_bytes", std::to_string(estimate));
  EXPECT_GE(estimate, growth);
  EXPECT_LE(estimate, 6 * growth + 16 * kMebibyte) << "growth " << growth;
}

TEST(MemoryEstimate, CoarseStartsAddTheirGridsSolversAtAFractionOfTheFoldsOwn) {
  ExtrapolationPlan plan;
  plan.mode_options = modes(20);
  plan.request.modes = {{kFoldMode, 1.0}};
  plan.request.max_linearised_fold_angle_deg = kFoldStepDegrees;
  plan.request.contact.mode = ContactMode::kOn;
  const auto estimate = [&](const Sheet& sheet, bool coarse_start) {
    plan.request.coarse_start = coarse_start;
    return extrapolation_bytes(sheet_size(sheet), plan, true);
  };
  // 80x80: the 40x40 and 20x20 grids below it; the alternating pattern nests none.
  const Sheet grid = modalfold::testing::make_sheet(modalfold::testing::square_mesh(80));
  const Sheet alternating = modalfold::testing::make_sheet(
      modalfold::testing::square_mesh(80, TriangulationPattern::kAlternating));
  EXPECT_EQ(sheet_size(grid).coarse_levels, 2);
  EXPECT_EQ(sheet_size(alternating).coarse_levels, 0);
  const std::int64_t alone = estimate(grid, false);
  const std::int64_t with_coarse = estimate(grid, true);
  EXPECT_GT(with_coarse, alone);
  // Each level holds a sixteenth of the last one's allowance and a quarter of its vectors.
  EXPECT_LT(with_coarse - alone, alone / 4);
  EXPECT_EQ(estimate(alternating, true), estimate(alternating, false));
  plan.request.method = ExtrapolationMethod::kLinear;
  EXPECT_EQ(estimate(grid, true), estimate(grid, false));
}

TEST(MemoryEstimate, ASessionsSheetStaysWithinTheEstimate) {
  std::unique_ptr<Sheet> sheet;
  const std::int64_t growth =
      peak_growth_bytes([] {},
                        [&] {
                          sheet = std::make_unique<Sheet>(
                              modalfold::testing::make_sheet(modalfold::testing::square_mesh(100)));
                        });
  ASSERT_GT(growth, 0);
  const std::int64_t estimate = session_bytes(101 * 101, 2 * 100 * 100);
  EXPECT_GE(estimate, growth);
  EXPECT_LE(estimate, 8 * growth + 16 * kMebibyte) << growth;
}

}  // namespace
}  // namespace modalfold::server
