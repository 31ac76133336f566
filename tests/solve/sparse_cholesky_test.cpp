#include "core/solve/sparse_cholesky.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstring>
#include <thread>

#include "core/mesh/mesh_generators.h"
#include "core/model/sheet.h"
#include "core/model/sheet_assembler.h"
#include "core/solve/column_groups.h"
#include "core/solve/static_solver.h"

namespace modalfold {
namespace {

/// Grid cells per side: large enough for supernodes big enough that CHOLMOD opens its OpenMP
/// regions (and for the relaxed amalgamation to merge many of them).
constexpr int kCells = 32;

/// A square sheet of `cells` grid cells per side.
Sheet square_sheet(int cells) {
  SheetSpec spec;
  spec.mesh = rectangle_sheet(0.2, 0.2, cells, cells, TriangulationPattern::kUniform).value();
  return std::move(Sheet::create(spec)).value();
}

/// The reduced Hessian (upper triangle) of a square sheet bent into a parabolic cylinder.
SparseCholesky::Matrix bent_sheet_hessian(const Sheet& sheet) {
  Eigen::VectorXd x = sheet.reference_positions();
  for (int v = 0; v < sheet.vertex_count(); ++v) x[3 * v + 2] = 2.0 * x[3 * v] * x[3 * v];
  SheetAssembler assembler(sheet, sheet.solver_dofs());
  Evaluation evaluation;
  assembler.evaluate(x, sheet.reference_rest_strains(), true, true, evaluation);
  return evaluation.hessian;
}

SparseCholesky::Matrix bent_sheet_hessian() { return bent_sheet_hessian(square_sheet(kCells)); }

Eigen::VectorXd right_hand_side(Eigen::Index n) {
  Eigen::VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i) b[i] = std::sin(0.7 * static_cast<double>(i) + 0.3);
  return b;
}

TEST(SparseCholesky, SolveWithoutAFactorizationIsNaNNotACrash) {
  const SparseCholesky::Matrix h = bent_sheet_hessian();
  SparseCholesky cholesky;
  const Eigen::VectorXd b = right_hand_side(h.rows());
  EXPECT_TRUE(cholesky.solve(b).array().isNaN().all());  // never analysed
  cholesky.analyze(h);
  EXPECT_TRUE(cholesky.solve(b).array().isNaN().all());  // analysed, not factored
  ASSERT_FALSE(cholesky.factorize(h, -1e300));           // not positive definite
  EXPECT_TRUE(cholesky.solve(b).array().isNaN().all());
  ASSERT_TRUE(cholesky.factorize(h));
  EXPECT_TRUE(cholesky.solve(Eigen::VectorXd(right_hand_side(h.rows() + 1))).array().isNaN().all());
  EXPECT_TRUE(cholesky.solve(b).allFinite());
}

TEST(SparseCholesky, SheetHessianSolvesToRoundOff) {
  const SparseCholesky::Matrix h = bent_sheet_hessian();
  SparseCholesky cholesky;
  cholesky.analyze(h);
  ASSERT_TRUE(cholesky.factorize(h));
  EXPECT_TRUE(cholesky.supernodal());
  const Eigen::VectorXd b = right_hand_side(h.rows());
  const Eigen::VectorXd y = cholesky.solve(b);
  const Eigen::VectorXd residual = h.selfadjointView<Eigen::Upper>() * y - b;
  EXPECT_LE(residual.norm(), 1e-10 * b.norm());
}

TEST(SparseCholesky, TheFactorsSizeIsKnownFromTheAnalysisAlone) {
  const SparseCholesky::Matrix h = bent_sheet_hessian();
  SparseCholesky cholesky;
  EXPECT_EQ(cholesky.factor_values(), 0);
  cholesky.analyze(h);
  // The factor holds at least the matrix's own triangle, and fill besides.
  EXPECT_GT(cholesky.factor_values(), h.nonZeros());
  EXPECT_GT(cholesky.factor_indices(), 0);
  EXPECT_LT(cholesky.factor_indices(), cholesky.factor_values());  // supernodes share their rows
  const std::int64_t analysed = cholesky.factor_values();
  ASSERT_TRUE(cholesky.factorize(h));
  EXPECT_EQ(cholesky.factor_values(), analysed);  // what the numeric factor then holds
}

TEST(SparseCholesky, IndefiniteMatrixIsReportedNotFactored) {
  SparseCholesky::Matrix h = bent_sheet_hessian();
  SparseCholesky cholesky;
  cholesky.analyze(h);
  // A negative diagonal entry makes the matrix indefinite.
  h.coeffRef(h.rows() / 2, h.rows() / 2) = -1.0;
  EXPECT_FALSE(cholesky.factorize(h));
  EXPECT_FALSE(cholesky.factorized());
}

TEST(SparseCholesky, LeavesTheCallersOpenMpSettingsAlone) {
  const SparseCholesky::Matrix h = bent_sheet_hessian();
  const int before = omp_get_max_active_levels();
  omp_set_max_active_levels(3);
  SparseCholesky cholesky;
  cholesky.analyze(h);
  ASSERT_TRUE(cholesky.factorize(h));
  (void)cholesky.solve(right_hand_side(h.rows()));
  EXPECT_EQ(omp_get_max_active_levels(), 3);
  // The assembler's parallel regions still get the team they ask for.
  int team = 0;
#pragma omp parallel num_threads(2)
  {
#pragma omp single
    team = omp_get_num_threads();
  }
  EXPECT_EQ(team, 2);
  omp_set_max_active_levels(before);
}

TEST(SparseCholesky, FactorIsBitIdenticalOnAnyThread) {
  const SparseCholesky::Matrix h = bent_sheet_hessian();
  const Eigen::VectorXd b = right_hand_side(h.rows());
  auto solve_once = [&] {
    SparseCholesky cholesky;
    cholesky.analyze(h);
    EXPECT_TRUE(cholesky.factorize(h));
    return cholesky.solve(b);
  };
  const Eigen::VectorXd first = solve_once();
  Eigen::VectorXd on_other_thread;
  std::thread worker([&] { on_other_thread = solve_once(); });
  worker.join();
  EXPECT_EQ(first, solve_once());
  EXPECT_EQ(first, on_other_thread);
}

/// Factor and solve at a BLAS thread count, in a fresh object.
Eigen::VectorXd solve_at(const SparseCholesky::Matrix& h, const Eigen::VectorXd& b, int threads) {
  SparseCholesky cholesky(CholeskyMethod::kSupernodal, threads);
  cholesky.analyze(h);
  EXPECT_TRUE(cholesky.factorize(h));
  return cholesky.solve(b);
}

bool same_bits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0;
}

TEST(SparseCholesky, EachThreadCountGivesTheSameBitsEveryTime) {
  const SparseCholesky::Matrix h = bent_sheet_hessian();
  const Eigen::VectorXd b = right_hand_side(h.rows());
  for (int threads : {1, 2}) {
    const Eigen::VectorXd first = solve_at(h, b, threads);
    EXPECT_TRUE(same_bits(first, solve_at(h, b, threads))) << threads << " threads";
    EXPECT_LT((h.selfadjointView<Eigen::Upper>() * first - b).norm(), 1e-8 * b.norm())
        << threads << " threads";
  }
  EXPECT_EQ(SparseCholesky(CholeskyMethod::kAuto, 0).threads(), 1);
}

TEST(SparseCholesky, ConcurrentFactorizationsAtOtherThreadCountsKeepTheirOwnBits) {
  const SparseCholesky::Matrix h = bent_sheet_hessian();
  const Eigen::VectorXd b = right_hand_side(h.rows());
  const Eigen::VectorXd one = solve_at(h, b, 1);
  const Eigen::VectorXd two = solve_at(h, b, 2);
  // The counts sum differently here (else this test could not fail): OpenBLAS's count is one
  // per process, so a factorization at 1 thread beside one at 2 must hold its own count.
  ASSERT_FALSE(same_bits(one, two));
  constexpr int kRounds = 3;
  bool one_kept = true, two_kept = true;
  std::thread other([&] {
    for (int r = 0; r < kRounds; ++r) two_kept = two_kept && same_bits(solve_at(h, b, 2), two);
  });
  for (int r = 0; r < kRounds; ++r) one_kept = one_kept && same_bits(solve_at(h, b, 1), one);
  other.join();
  EXPECT_TRUE(one_kept);
  EXPECT_TRUE(two_kept);
}

/// Newton iterations of bend_further: enough to take full and shifted steps, few enough to
/// keep the test at a second.
constexpr int kNewtonIterations = 4;

/// Newton iterations of the bent sheet toward rest angles of a further bend, at a thread
/// count (assembly and factorization both use it).
SolveResult bend_further(int threads) {
  SheetSpec spec;
  spec.mesh = rectangle_sheet(0.2, 0.2, kCells, kCells, TriangulationPattern::kUniform).value();
  const Sheet sheet = std::move(Sheet::create(spec)).value();
  auto bent = [&](double bend) {
    Eigen::VectorXd x = sheet.reference_positions();
    for (int v = 0; v < sheet.vertex_count(); ++v) x[3 * v + 2] = bend * x[3 * v] * x[3 * v];
    return x;
  };
  NewtonOptions options;
  options.threads = threads;
  StaticSolver solver(sheet, options);
  return solver.solve(bent(2.0), sheet.hinge_angles(bent(2.4)), {}, kNewtonIterations);
}

TEST(SparseCholesky, ANewtonSolveAtTwoThreadsRepeatsItsBits) {
  const SolveResult first = bend_further(2);
  const SolveResult again = bend_further(2);
  EXPECT_TRUE(same_bits(first.positions, again.positions));
  EXPECT_EQ(first.iterations, again.iterations);
  EXPECT_EQ(first.energy, again.energy);
  // Another thread count sums in another order: the same iterates to round-off.
  const SolveResult serial = bend_further(1);
  EXPECT_EQ(serial.iterations, first.iterations);
  EXPECT_LT((serial.positions - first.positions).cwiseAbs().maxCoeff(), 1e-9);
}

/// Whether `order` eliminates each group's columns together, in ascending order.
bool groups_together(const std::vector<int>& order, const ColumnGroups& groups) {
  std::vector<char> done(static_cast<size_t>(groups.count), 0);
  for (size_t k = 0; k < order.size(); ++k) {
    const int g = groups.group[static_cast<size_t>(order[k])];
    const bool continues = k > 0 && groups.group[static_cast<size_t>(order[k - 1])] == g;
    if (continues ? order[k] < order[k - 1] : done[static_cast<size_t>(g)] != 0) return false;
    done[static_cast<size_t>(g)] = 1;
  }
  return true;
}

/// How much more a grouped nested dissection may fill than METIS on the matrix's own graph.
constexpr double kGroupedFillAllowance = 1.1;

TEST(SparseCholesky, WhereAmdFillsLittleColumnGroupsChangeNoBit) {
  const Sheet sheet = square_sheet(kCells);
  const SparseCholesky::Matrix h = bent_sheet_hessian(sheet);
  const Eigen::VectorXd b = right_hand_side(h.rows());
  SparseCholesky plain, grouped;
  grouped.set_column_groups(vertex_groups(sheet.solver_dofs()));
  plain.analyze(h);
  grouped.analyze(h);
  EXPECT_EQ(plain.ordering(), grouped.ordering());
  ASSERT_TRUE(plain.factorize(h));
  ASSERT_TRUE(grouped.factorize(h));
  EXPECT_TRUE(same_bits(plain.solve(b), grouped.solve(b)));
}

TEST(SparseCholesky, NestedDissectionOfColumnGroupsKeepsThemTogetherAtTheSameFill) {
  const Sheet sheet = square_sheet(kCells);
  const SparseCholesky::Matrix h = bent_sheet_hessian(sheet);
  const ColumnGroups groups = vertex_groups(sheet.solver_dofs());
  SparseCholesky plain(CholeskyMethod::kAuto, 1, CholeskyOrdering::kNestedDissection);
  SparseCholesky grouped(CholeskyMethod::kAuto, 1, CholeskyOrdering::kNestedDissection);
  grouped.set_column_groups(groups);
  plain.analyze(h);
  grouped.analyze(h);
  EXPECT_TRUE(groups_together(grouped.ordering(), groups));
  EXPECT_NE(plain.ordering(), grouped.ordering());
  EXPECT_LE(static_cast<double>(grouped.factor_values()),
            kGroupedFillAllowance * static_cast<double>(plain.factor_values()));
  ASSERT_TRUE(grouped.factorize(h));
  const Eigen::VectorXd b = right_hand_side(h.rows());
  const Eigen::VectorXd residual = h.selfadjointView<Eigen::Upper>() * grouped.solve(b) - b;
  EXPECT_LE(residual.norm(), 1e-10 * b.norm());
}

/// Cells per side of a sheet whose Hessian AMD fills enough that CHOLMOD's default strategy
/// tries METIS, and keeps it (at 32 cells it keeps AMD).
constexpr int kNestedDissectionCells = 112;

TEST(SparseCholesky, WhereAmdFillsMuchTheColumnGroupsAreOrderedByNestedDissection) {
  const Sheet sheet = square_sheet(kNestedDissectionCells);
  const SparseCholesky::Matrix h = bent_sheet_hessian(sheet);
  const ColumnGroups groups = vertex_groups(sheet.solver_dofs());
  SparseCholesky plain, grouped;
  SparseCholesky dissected(CholeskyMethod::kAuto, 1, CholeskyOrdering::kNestedDissection);
  grouped.set_column_groups(groups);
  dissected.set_column_groups(groups);
  plain.analyze(h);
  grouped.analyze(h);
  dissected.analyze(h);
  EXPECT_EQ(grouped.ordering(), dissected.ordering());
  EXPECT_LE(static_cast<double>(grouped.factor_values()),
            kGroupedFillAllowance * static_cast<double>(plain.factor_values()));
}

}  // namespace
}  // namespace modalfold
