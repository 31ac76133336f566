// The trade-off tool's parts on synthetic studies (the study itself takes ~15 min): output
// directory, hand-written text kept across reruns, the reference not compared with itself,
// and the recommendation's same-energy solver reference.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "bench/tradeoff/report_files.h"
#include "bench/tradeoff/tradeoff_report.h"
#include "bench/tradeoff/tradeoff_study.h"

namespace modalfold::bench {
namespace {

namespace fs = std::filesystem;

constexpr int kCoarse = 10;
constexpr int kFine = 20;
constexpr int kRigid = 6;
// Synthetic errors: the coarse mesh is off by kDiscretisation, a preset's fold differs from
// precise (other d̂) by kContactModel, and from precise with its own d̂ by kSolver.
constexpr double kDiscretisation = 0.1;
constexpr double kContactModel = 0.02;
constexpr double kSolver = 1e-9;
constexpr double kFoldAmplitude = 0.02;  ///< [m]
constexpr double kStrain = 1e-3;

/// A fresh directory under the system temp dir, removed at the end of the test.
class TempDir {
 public:
  explicit TempDir(const std::string& name)
      : path_(fs::temp_directory_path() /
              ("modalfold_tradeoff_" + name + "_" + std::to_string(getpid()))) {
    fs::remove_all(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::string read(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

size_t count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

/// Grid vertex positions of the square sheet (as rectangle_sheet orders them) with a
/// smooth out-of-plane field z = amplitude sin(π x / L) sin(π y / L).
Eigen::VectorXd sheet_field(int resolution, double amplitude, int wave = 1) {
  Eigen::VectorXd x(3 * (resolution + 1) * (resolution + 1));
  for (int j = 0; j <= resolution; ++j) {
    for (int i = 0; i <= resolution; ++i) {
      const int v = j * (resolution + 1) + i;
      const double s = static_cast<double>(i) / resolution;
      const double t = static_cast<double>(j) / resolution;
      x.segment<3>(3 * v) << s * kSheetSize, t * kSheetSize,
          amplitude * std::sin(std::numbers::pi * wave * s) * std::sin(std::numbers::pi * t);
    }
  }
  return x;
}

ModesCase modes(int resolution, double relative_error) {
  ModesCase out;
  out.ok = true;
  out.seconds = 1.0;
  out.rigid_count = kRigid;
  out.eigenvalues = Eigen::VectorXd::Zero(kModeCount);
  out.vectors.resize(3 * (resolution + 1) * (resolution + 1), kModeCount);
  for (int k = 0; k < kModeCount; ++k) {
    if (k >= kRigid) out.eigenvalues[k] = (k - kRigid + 1) * (1.0 + relative_error);
    out.vectors.col(k) = sheet_field(resolution, 1.0, k + 1).normalized();
  }
  return out;
}

FoldCase fold(int resolution, double relative_error, double seconds) {
  FoldCase out;
  out.ok = true;
  out.completed = true;
  out.seconds = seconds;
  out.positions = sheet_field(resolution, kFoldAmplitude * (1.0 + relative_error));
  out.max_in_plane_strain = kStrain * (1.0 + relative_error);
  return out;
}

/// Hinge only, resolutions 10 and 20, every preset; precise at 20 is the reference. Folds of
/// draft and balanced at 20 differ from precise by kContactModel (their d̂ is not precise's);
/// `same_energy_error` is their distance from precise run with their own d̂.
Study synthetic_study(double same_energy_error) {
  Study study;
  study.plan.resolutions = {kCoarse, kFine};
  study.plan.max_fold_resolution = kFine;
  study.plan.models = {BendingModel::kHinge};
  const double seconds[] = {2.0, 1.0, 3.0};  // draft, balanced, precise: balanced cheapest
  for (int r : study.plan.resolutions) {
    for (size_t q = 0; q < study.plan.qualities.size(); ++q) {
      const v1::Quality quality = study.plan.qualities[q];
      const bool precise = quality == v1::QUALITY_PRECISE;
      const double error = r == kCoarse ? kDiscretisation : (precise ? 0.0 : kContactModel);
      CaseRow row;
      row.key = {r, BendingModel::kHinge, quality};
      row.modes = modes(r, r == kCoarse ? kDiscretisation : 0.0);
      row.fold = fold(r, error, seconds[q]);
      study.rows.push_back(std::move(row));
    }
  }
  CaseRow ref;
  ref.key = {kFine, BendingModel::kHinge, v1::QUALITY_PRECISE,
             contact_fraction_of({kFine, BendingModel::kHinge, v1::QUALITY_BALANCED})};
  ref.fold = fold(kFine, kContactModel + same_energy_error, seconds[2]);
  study.solver_references.push_back(std::move(ref));
  return study;
}

TEST(TradeoffTool, OutputDirectoryIsCreatedWhenMissing) {
  const TempDir temp("out");
  const fs::path nested = temp.path() / "a" / "b";
  ASSERT_TRUE(prepare_output_directory(nested.string()).ok());
  EXPECT_TRUE(fs::is_directory(nested));
  EXPECT_TRUE(prepare_output_directory(nested.string()).ok()) << "an existing directory is fine";
  std::ofstream(temp.path() / "file") << "x";
  const Status status = prepare_output_directory((temp.path() / "file").string());
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.to_string().find("--out"), std::string::npos) << status.to_string();
}

TEST(TradeoffTool, RerunKeepsTheHandWrittenSection) {
  const TempDir temp("md");
  ASSERT_TRUE(prepare_output_directory(temp.path().string()).ok());
  const std::string path = (temp.path() / "tradeoff.md").string();
  Study study = synthetic_study(kSolver);
  compare_against_reference(study);
  recommend(study);
  ASSERT_TRUE(write_tradeoff_markdown(study, path, "tradeoff.png").ok());
  const std::string first = read(path);
  EXPECT_EQ(count(first, kHandWrittenBegin), 1u);
  EXPECT_EQ(count(first, kHandWrittenEnd), 1u);

  // A person replaces the placeholder; the next run must keep the text, once.
  const std::string mine = "\n## Decision and findings\n\n* Default stays balanced, because.\n\n";
  const size_t begin = first.find(kHandWrittenBegin) + std::string(kHandWrittenBegin).size();
  const size_t end = first.find(kHandWrittenEnd);
  std::ofstream(path) << first.substr(0, begin) + mine + first.substr(end);
  study.date = "a later run";
  ASSERT_TRUE(write_tradeoff_markdown(study, path, "tradeoff.png").ok());
  const std::string second = read(path);
  EXPECT_EQ(count(second, mine), 1u);
  EXPECT_EQ(count(second, kHandWrittenBegin), 1u);
  EXPECT_NE(second.find("a later run"), std::string::npos) << "the generated part is regenerated";
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST(TradeoffTool, FileWithoutMarkersGetsThePlaceholder) {
  const TempDir temp("plain");
  ASSERT_TRUE(prepare_output_directory(temp.path().string()).ok());
  const std::string path = (temp.path() / "tradeoff.md").string();
  std::ofstream(path) << "# old report without markers\n";
  EXPECT_EQ(read_hand_written(path), "");
  EXPECT_EQ(read_hand_written((temp.path() / "missing.md").string()), "");
  EXPECT_NE(hand_written_block("").find("Decision and findings"), std::string::npos);
}

TEST(TradeoffTool, ReferenceIsNotComparedWithItself) {
  Study study = synthetic_study(kSolver);
  compare_against_reference(study);
  const CaseRow* reference = find_row(study, kFine, BendingModel::kHinge, v1::QUALITY_PRECISE);
  ASSERT_NE(reference, nullptr);
  EXPECT_TRUE(reference->is_mode_reference);
  EXPECT_TRUE(reference->is_fold_reference);
  EXPECT_FALSE(reference->modes_compared);
  EXPECT_FALSE(reference->folds_compared);
  const CaseRow* balanced = find_row(study, kFine, BendingModel::kHinge, v1::QUALITY_BALANCED);
  ASSERT_NE(balanced, nullptr);
  EXPECT_FALSE(balanced->is_mode_reference);
  EXPECT_TRUE(balanced->modes_compared);
  EXPECT_NEAR(balanced->fold_accuracy.strain_error, kContactModel, 1e-12);
  ASSERT_TRUE(balanced->fold_solver_compared);
  EXPECT_NEAR(balanced->fold_solver_accuracy.strain_error, kSolver / (1.0 + kContactModel), 1e-12);
  const CaseRow* coarse = find_row(study, kCoarse, BendingModel::kHinge, v1::QUALITY_PRECISE);
  ASSERT_NE(coarse, nullptr);
  EXPECT_TRUE(coarse->modes_compared);
  EXPECT_NEAR(coarse->mode_accuracy.max_eigenvalue_error, kDiscretisation, 1e-12);
}

TEST(TradeoffTool, ContactModelDifferenceIsNotChargedAsSolverError) {
  // Against precise's own (smaller) d̂ the folds differ by kContactModel, a fifth of the
  // discretisation error; against precise with their d̂ only by kSolver: balanced qualifies.
  Study study = synthetic_study(kSolver);
  compare_against_reference(study);
  recommend(study);
  EXPECT_EQ(study.recommended, v1::QUALITY_BALANCED) << study.recommendation_reason;
}

TEST(TradeoffTool, LargeSolverErrorStillRulesAPresetOut) {
  Study study = synthetic_study(kContactModel);  // same d̂, still 2 % off: a solver error
  compare_against_reference(study);
  recommend(study);
  EXPECT_EQ(study.recommended, v1::QUALITY_PRECISE) << study.recommendation_reason;
}

TEST(TradeoffTool, EachModelFoldsUpToItsOwnReference) {
  StudyPlan plan;
  plan.resolutions = {10, 20, 40, 80};
  plan.max_fold_resolution = 80;
  plan.max_shape_operator_fold_resolution = 40;
  EXPECT_EQ(plan.fold_reference_resolution(BendingModel::kHinge), 80);
  EXPECT_EQ(plan.fold_reference_resolution(BendingModel::kShapeOperator), 40);
  EXPECT_TRUE(plan.folds_at(80, BendingModel::kHinge));
  EXPECT_FALSE(plan.folds_at(80, BendingModel::kShapeOperator));
  EXPECT_TRUE(plan.folds_at(40, BendingModel::kShapeOperator));
  EXPECT_EQ(fold_reference_text(plan), "80x80 (hinge), 40x40 (shape_operator)");
  // A limit between resolutions falls back to the finest resolution below it.
  plan.max_fold_resolution = 50;
  EXPECT_EQ(plan.fold_reference_resolution(BendingModel::kHinge), 40);
}

/// Grid positions with z = amplitude s² t (s, t in [0, 1]): no symmetry of the square maps it
/// onto itself.
FoldCase asymmetric_fold(double amplitude) {
  FoldCase out;
  out.ok = true;
  out.completed = true;
  out.max_in_plane_strain = kStrain;
  out.positions = sheet_field(kFine, 0.0);
  for (int v = 0; v < out.positions.size() / 3; ++v) {
    const double s = out.positions[3 * v] / kSheetSize;
    const double t = out.positions[3 * v + 1] / kSheetSize;
    out.positions[3 * v + 2] = amplitude * s * s * t;
  }
  return out;
}

TEST(TradeoffTool, SymmetricCopiesOfAFoldAreTheSameShape) {
  const FoldCase reference = asymmetric_fold(kFoldAmplitude);
  for (int symmetry = 1; symmetry < kSquareSymmetries; ++symmetry) {
    FoldCase copy = reference;
    copy.positions = relabelled(reference.positions, kFine, symmetry);
    // Relabelling really moves vertices: without the symmetry search this copy is far away.
    EXPECT_GT((copy.positions - reference.positions).norm(), 1e-3) << "symmetry " << symmetry;
    EXPECT_LT(compare_folds(copy, kFine, reference, kFine).shape_distance, 1e-12)
        << "symmetry " << symmetry;
  }
  // A different fold stays different under every symmetry.
  const FoldCase deeper = asymmetric_fold(2.0 * kFoldAmplitude);
  EXPECT_GT(compare_folds(deeper, kFine, reference, kFine).shape_distance, 1e-3);
}

}  // namespace
}  // namespace modalfold::bench
