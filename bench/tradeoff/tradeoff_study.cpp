#include "bench/tradeoff/tradeoff_study.h"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <limits>

namespace modalfold::bench {
namespace {

/// A preset is accurate enough to be the default when its solver error at the reference
/// resolution (its distance from the precise reference on the same mesh) is at most this
/// share of the discretisation error one refinement coarser (precise at half the
/// resolution): then refining the mesh, not tightening the solver, is what buys accuracy.
constexpr double kSolverErrorShare = 0.1;

double load_average() {
  double load[1] = {0.0};
  return getloadavg(load, 1) == 1 ? load[0] : std::numeric_limits<double>::quiet_NaN();
}

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M UTC", &tm);
  return text;
}

int vertex_count(int resolution) { return (resolution + 1) * (resolution + 1); }

/// The fold that `row` (at the fold reference resolution) is held against for its solver
/// error: the precise run with the same contact d̂.
const CaseRow* solver_reference(const Study& study, const CaseRow& row) {
  const double fraction = contact_fraction_of(row.key);
  for (const CaseRow& ref : study.solver_references) {
    if (ref.key.bending == row.key.bending && contact_fraction_of(ref.key) == fraction) return &ref;
  }
  const CaseRow* precise = find_row(study, study.plan.fold_reference_resolution(row.key.bending),
                                    row.key.bending, v1::QUALITY_PRECISE);
  return precise != nullptr && contact_fraction_of(precise->key) == fraction ? precise : nullptr;
}

}  // namespace

void compare_against_reference(Study& study) {
  const int ref_res = study.plan.reference_resolution();
  for (CaseRow& row : study.rows) {
    const int fold_ref_res = study.plan.fold_reference_resolution(row.key.bending);
    const CaseRow* ref = find_row(study, ref_res, row.key.bending, v1::QUALITY_PRECISE);
    row.is_mode_reference = ref == &row;
    if (ref != nullptr && !row.is_mode_reference && row.modes.ok && ref->modes.ok) {
      row.mode_accuracy = compare_modes(row.modes, row.key.resolution, ref->modes, ref_res);
      row.modes_compared = true;
    }
    const CaseRow* fold_ref = find_row(study, fold_ref_res, row.key.bending, v1::QUALITY_PRECISE);
    row.is_fold_reference = fold_ref == &row;
    if (fold_ref != nullptr && !row.is_fold_reference && row.fold.ok && fold_ref->fold.ok) {
      row.fold_accuracy = compare_folds(row.fold, row.key.resolution, fold_ref->fold, fold_ref_res);
      row.folds_compared = true;
    }
    const CaseRow* same_energy = solver_reference(study, row);
    if (row.key.resolution == fold_ref_res && same_energy != nullptr && same_energy != &row &&
        row.fold.ok && same_energy->fold.ok) {
      row.fold_solver_accuracy =
          compare_folds(row.fold, fold_ref_res, same_energy->fold, fold_ref_res);
      row.fold_solver_compared = true;
    }
  }
  for (BendingModel bending : study.plan.models) {
    const CaseRow* ref = find_row(study, ref_res, bending, v1::QUALITY_PRECISE);
    study.reference_flexible.push_back(
        ref != nullptr && ref->modes.ok
            ? Eigen::VectorXd(ref->modes.eigenvalues.tail(ref->modes.eigenvalues.size() -
                                                          ref->modes.rigid_count))
            : Eigen::VectorXd());
  }
}

namespace {

void add_scaling_row(Study& study, BendingModel bending, const std::string& task,
                     const std::vector<double>& seconds) {
  ScalingRow row;
  row.bending = bending;
  row.task = task;
  for (size_t i = 0; i < study.plan.resolutions.size(); ++i) {
    row.vertices.push_back(vertex_count(study.plan.resolutions[i]));
  }
  row.seconds = seconds;
  row.exponent = log_log_slope(row.vertices, row.seconds);
  study.scaling.push_back(std::move(row));
}

void fit_scaling(Study& study, const std::vector<std::vector<BlockTimes>>& blocks) {
  for (size_t m = 0; m < study.plan.models.size(); ++m) {
    const BendingModel bending = study.plan.models[m];
    std::vector<double> assembly, factorization, newton, modes, fold;
    for (size_t r = 0; r < study.plan.resolutions.size(); ++r) {
      const BlockTimes& b = blocks[m][r];
      const double nan = std::numeric_limits<double>::quiet_NaN();
      assembly.push_back(b.ok ? b.assembly : nan);
      factorization.push_back(b.ok ? b.factorization : nan);
      newton.push_back(b.ok ? b.newton_iteration : nan);
      const CaseRow* row =
          find_row(study, study.plan.resolutions[r], bending, v1::QUALITY_BALANCED);
      modes.push_back(row != nullptr && row->modes.ok ? row->modes.seconds : nan);
      fold.push_back(row != nullptr && row->fold.ok ? row->fold.seconds : nan);
    }
    add_scaling_row(study, bending, "assembly (energy, gradient, Hessian)", assembly);
    add_scaling_row(study, bending, "numeric factorization", factorization);
    add_scaling_row(study, bending, "one Newton iteration", newton);
    add_scaling_row(study, bending, "20 modes", modes);
    add_scaling_row(study, bending, "extrapolation of mode 10", fold);
  }
}

/// The resolution below `fine` in `resolutions` (fine itself if there is none).
int next_coarser(const std::vector<int>& resolutions, int fine) {
  int coarser = fine;
  for (int r : resolutions) {
    if (r < fine) coarser = r;
  }
  return coarser;
}

/// Largest ratio, over models and measures, of a preset's solver error to the
/// discretisation error it is held against; infinity when something is missing or failed.
double worst_error_share(const Study& study, v1::Quality quality, std::string& why) {
  const StudyPlan& plan = study.plan;
  const int fine = plan.reference_resolution();
  const int coarse = next_coarser(plan.resolutions, fine);
  double worst = 0.0;
  for (BendingModel bending : plan.models) {
    const int fold_fine = plan.fold_reference_resolution(bending);
    const int fold_coarse = next_coarser(plan.resolutions, fold_fine);
    if (coarse == fine || fold_coarse == fold_fine) {
      why = "needs at least two resolutions";
      return std::numeric_limits<double>::infinity();
    }
    for (int r : plan.resolutions) {
      const CaseRow* row = find_row(study, r, bending, quality);
      if (plan.folds_at(r, bending) && (row == nullptr || !row->fold.ok || !row->fold.completed)) {
        why = fmt::format("{} at {}x{} ({}) did not complete the fold", quality_name(quality), r, r,
                          bending_name(bending));
        return std::numeric_limits<double>::infinity();
      }
    }
    const CaseRow* p = find_row(study, fine, bending, quality);
    const CaseRow* d = find_row(study, coarse, bending, v1::QUALITY_PRECISE);
    const CaseRow* pf = find_row(study, fold_fine, bending, quality);
    const CaseRow* df = find_row(study, fold_coarse, bending, v1::QUALITY_PRECISE);
    if (p == nullptr || d == nullptr || pf == nullptr || df == nullptr || !p->modes_compared ||
        !d->modes_compared || !pf->fold_solver_compared || !df->folds_compared) {
      why = "a comparison is missing";
      return std::numeric_limits<double>::infinity();
    }
    const double pairs[4][2] = {
        {p->mode_accuracy.max_eigenvalue_error, d->mode_accuracy.max_eigenvalue_error},
        {1.0 - p->mode_accuracy.min_subspace_mac, 1.0 - d->mode_accuracy.min_subspace_mac},
        {pf->fold_solver_accuracy.shape_distance, df->fold_accuracy.shape_distance},
        {pf->fold_solver_accuracy.strain_error, df->fold_accuracy.strain_error}};
    for (const auto& pair : pairs) {
      if (pair[1] > 0) worst = std::max(worst, pair[0] / pair[1]);
    }
  }
  return worst;
}

double total_seconds(const Study& study, v1::Quality quality) {
  double total = 0.0;
  for (const CaseRow& row : study.rows) {
    if (row.key.quality == quality) total += row.modes.seconds + row.fold.seconds;
  }
  return total;
}

}  // namespace

void recommend(Study& study) {
  const int fine = study.plan.reference_resolution();
  std::string reasons;
  v1::Quality best = v1::QUALITY_PRECISE;
  double best_seconds = total_seconds(study, v1::QUALITY_PRECISE);
  for (v1::Quality quality : {v1::QUALITY_DRAFT, v1::QUALITY_BALANCED}) {
    std::string why;
    const double share = worst_error_share(study, quality, why);
    if (std::isfinite(share)) {
      why = fmt::format("worst solver/discretisation error ratio {:.2g}", share);
    }
    reasons += fmt::format("{}: {}. ", quality_name(quality), why);
    const double seconds = total_seconds(study, quality);
    if (share <= kSolverErrorShare && seconds < best_seconds) {
      best = quality;
      best_seconds = seconds;
    }
  }
  study.recommended = best;
  study.recommendation_reason = fmt::format(
      "Rule: the cheapest preset (total CPU time of its cases) whose error on the reference mesh "
      "({0}x{0} for modes, {1} for folds) against the precise preset is at most {2} of precise's "
      "error one resolution "
      "coarser (every measure, both models) and whose folds all complete. A fold is held against "
      "precise run with the preset's own contact d̂: d̂ is part of the energy, and with precise's "
      "smaller d̂ the difference would be a different contact model, not solver error. {3}",
      fine, fold_reference_text(study.plan), kSolverErrorShare, reasons);
}

int StudyPlan::fold_reference_resolution(BendingModel bending) const {
  const int limit = bending == BendingModel::kShapeOperator ? max_shape_operator_fold_resolution
                                                            : max_fold_resolution;
  int fold_ref = resolutions.front();
  for (int r : resolutions) {
    if (r <= limit) fold_ref = r;
  }
  return fold_ref;
}

std::string fold_reference_text(const StudyPlan& plan) {
  std::string text;
  for (BendingModel bending : plan.models) {
    const int r = plan.fold_reference_resolution(bending);
    text += fmt::format("{}{}x{} ({})", text.empty() ? "" : ", ", r, r, bending_name(bending));
  }
  return text;
}

double log_log_slope(const std::vector<double>& x, const std::vector<double>& y) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (size_t i = 0; i < std::min(x.size(), y.size()); ++i) {
    if (!(x[i] > 0) || !(y[i] > 0) || !std::isfinite(y[i])) continue;
    const double lx = std::log(x[i]);
    const double ly = std::log(y[i]);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
    ++n;
  }
  const double denominator = n * sxx - sx * sx;
  if (n < 2 || denominator <= 0) return std::numeric_limits<double>::quiet_NaN();
  return (n * sxy - sx * sy) / denominator;
}

const CaseRow* find_row(const Study& study, int resolution, BendingModel bending,
                        v1::Quality quality) {
  for (const CaseRow& row : study.rows) {
    if (row.key.resolution == resolution && row.key.bending == bending &&
        row.key.quality == quality) {
      return &row;
    }
  }
  return nullptr;
}

Study run_study(const StudyPlan& plan) {
  Study study;
  study.plan = plan;
  study.date = utc_now();
  study.load_before = load_average();
  const auto start = std::chrono::steady_clock::now();
  const auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  for (BendingModel bending : plan.models) {
    for (int resolution : plan.resolutions) {
      for (v1::Quality quality : plan.qualities) {
        CaseRow row;
        row.key = {resolution, bending, quality};
        row.vertices = vertex_count(resolution);
        row.modes = run_modes_case(row.key);
        row.plate = run_plate_case(row.key);
        if (plan.folds_at(resolution, bending)) {
          row.fold = run_fold_case(row.key);
        } else {
          row.fold.error = "not run";
        }
        std::fprintf(
            stderr,
            "[%7.1f s] %-14s %3dx%-3d %-8s modes %s %.3f s, plate %s %.3f s, fold %s %.3f s\n",
            elapsed(), bending_name(bending).c_str(), resolution, resolution,
            quality_name(quality).c_str(), row.modes.ok ? "ok" : row.modes.error.c_str(),
            row.modes.seconds, row.plate.ok ? "ok" : row.plate.error.c_str(), row.plate.seconds,
            row.fold.ok ? (row.fold.completed ? "ok" : "incomplete") : row.fold.error.c_str(),
            row.fold.seconds);
        study.rows.push_back(std::move(row));
      }
    }
  }
  for (BendingModel bending : plan.models) {
    for (v1::Quality quality : plan.qualities) {
      CaseRow row;
      row.key = {plan.fold_reference_resolution(bending), bending, quality};
      if (solver_reference(study, row) != nullptr) continue;  // precise's own d̂, or already run
      CaseRow ref;
      ref.key = {row.key.resolution, bending, v1::QUALITY_PRECISE, contact_fraction_of(row.key)};
      ref.vertices = vertex_count(ref.key.resolution);
      ref.fold = run_fold_case(ref.key);
      std::fprintf(stderr, "[%7.1f s] %-14s %3dx%-3d precise, d̂ %g of an edge: fold %s %.3f s\n",
                   elapsed(), bending_name(bending).c_str(), ref.key.resolution, ref.key.resolution,
                   ref.key.contact_activation_fraction, ref.fold.ok ? "ok" : ref.fold.error.c_str(),
                   ref.fold.seconds);
      study.solver_references.push_back(std::move(ref));
    }
  }
  std::vector<std::vector<BlockTimes>> blocks(plan.models.size());
  for (size_t m = 0; m < plan.models.size(); ++m) {
    for (int resolution : plan.resolutions) {
      blocks[m].push_back(run_block_times(resolution, plan.models[m]));
      std::fprintf(stderr, "[%7.1f s] blocks %-14s %3dx%-3d %s\n", elapsed(),
                   bending_name(plan.models[m]).c_str(), resolution, resolution,
                   blocks[m].back().ok ? "ok" : blocks[m].back().error.c_str());
    }
  }
  compare_against_reference(study);
  fit_scaling(study, blocks);
  recommend(study);
  study.wall_seconds = elapsed();
  study.load_after = load_average();
  return study;
}

}  // namespace modalfold::bench
