/// Speed versus accuracy (issue #10): every quality preset and bending model on the square
/// sheet at several resolutions, timed and compared with a precise fine-mesh reference;
/// writes <out>/tradeoff.md and <out>/tradeoff.png. Built by CI, not run by it (minutes).
///
///   tradeoff_bench [--quick] [--max-resolution N] [--max-fold-resolution N]
///                  [--max-shape-operator-fold-resolution N] [--out DIR]
///
/// --quick: resolutions 10 and 20 only (a smoke run of about a minute); --max-resolution N:
/// the resolutions 10, 20, 40, ... up to N (default 80, the modes' reference);
/// --max-fold-resolution N: the folds of both models stop there at the latest (default 80,
/// their reference); --max-shape-operator-fold-resolution N: the shape operator's folds stop
/// there (default 80; its folds cost the most); --out: directory for the two files (default
/// docs; created if missing). A rerun keeps the hand-written part of tradeoff.md
/// (report_files.h).

#include <fmt/format.h>

#include <Eigen/Core>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench/tradeoff/report_files.h"
#include "bench/tradeoff/tradeoff_report.h"
#include "bench/tradeoff/tradeoff_study.h"

using namespace modalfold;
using namespace modalfold::bench;

namespace {

constexpr int kCoarsest = 10;       ///< cells per side of the coarsest sheet
constexpr int kDefaultFinest = 80;  ///< the reference; 160 does not fit the time budget
constexpr int kQuickFinest = 20;
constexpr int kDefaultFoldFinest = 80;
constexpr int kDefaultShapeOperatorFoldFinest = 80;
constexpr int kLargestSupported = 320;  ///< beyond this one case takes hours here
constexpr int kUsageError = 2;

struct Flags {
  int finest = kDefaultFinest;
  int fold_finest = kDefaultFoldFinest;
  int shape_operator_fold_finest = kDefaultShapeOperatorFoldFinest;
  std::string out = "docs";
};

bool parse(int argc, char** argv, Flags& flags, std::string& error) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--quick") {
      flags.finest = kQuickFinest;
      flags.fold_finest = kQuickFinest;
      flags.shape_operator_fold_finest = kQuickFinest;
    } else if (arg == "--max-resolution" || arg == "--max-fold-resolution" ||
               arg == "--max-shape-operator-fold-resolution" || arg == "--out") {
      if (i + 1 >= argc) {
        error = arg + " needs a value";
        return false;
      }
      const std::string value = argv[++i];
      if (arg == "--out") {
        flags.out = value;
        continue;
      }
      char* end = nullptr;
      const long n = std::strtol(value.c_str(), &end, 10);
      bool doubling = n >= kCoarsest && n <= kLargestSupported && *end == '\0';
      for (long r = n; doubling && r > kCoarsest; r /= 2) doubling = r % 2 == 0;
      if (!doubling) {
        error = fmt::format("{}: must be {} times a power of two up to {}, got '{}'", arg,
                            kCoarsest, kLargestSupported, value);
        return false;
      }
      (arg == "--max-resolution"        ? flags.finest
       : arg == "--max-fold-resolution" ? flags.fold_finest
                                        : flags.shape_operator_fold_finest) = static_cast<int>(n);
    } else {
      error = "unknown argument '" + arg +
              "' (usage: tradeoff_bench [--quick] [--max-resolution N] [--max-fold-resolution N] "
              "[--max-shape-operator-fold-resolution N] [--out DIR])";
      return false;
    }
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  Flags flags;
  std::string error;
  if (!parse(argc, argv, flags, error)) {
    std::fprintf(stderr, "tradeoff_bench: %s\n", error.c_str());
    return kUsageError;
  }
  // Before the study (tens of minutes), not after it: a missing --out directory is created.
  if (const Status status = prepare_output_directory(flags.out); !status.ok()) {
    std::fprintf(stderr, "tradeoff_bench: %s\n", status.to_string().c_str());
    return kUsageError;
  }
  // Case processes are forked: the parent must never start OpenMP threads (forked_run.h).
  Eigen::setNbThreads(1);
  StudyPlan plan;
  plan.max_fold_resolution = flags.fold_finest;
  plan.max_shape_operator_fold_resolution =
      std::min(flags.fold_finest, flags.shape_operator_fold_finest);
  for (int r = kCoarsest; r <= flags.finest; r *= 2) plan.resolutions.push_back(r);
  const Study study = run_study(plan);
  const std::string md = flags.out + "/tradeoff.md";
  const std::string png = flags.out + "/tradeoff.png";
  for (const Status& status :
       {write_tradeoff_plot(study, png), write_tradeoff_markdown(study, md, "tradeoff.png")}) {
    if (!status.ok()) {
      std::fprintf(stderr, "tradeoff_bench: %s\n", status.to_string().c_str());
      return 1;
    }
  }
  std::printf("wrote %s and %s (%.0f s)\n", md.c_str(), png.c_str(), study.wall_seconds);
  return 0;
}
