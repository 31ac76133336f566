#pragma once
/// What the self-contact term remembers about the straight steps x → x + dx it was asked to
/// bound, so that the states the line search then tries on a step, and the update at its
/// end, reuse that work instead of searching again: the candidates of the step's swept search,
/// the last step the height-field certificate cleared, and the last step the relative-motion
/// tree cleared for one broad-phase build. A state counts as on a step when it lies on the
/// straight path up to rounding (on_path).

#include <Eigen/Core>

#include "core/contact/broad_phase/broad_phase.h"

namespace modalfold {

/// Largest vertex distance of y from the point x + t dx of the straight path that its
/// projection picks (t clamped to [0, 1]): every pair's distance at y is within twice this
/// of its distance at that point.
double offset_from_path(const Eigen::VectorXd& x, const Eigen::VectorXd& dx,
                        const Eigen::VectorXd& y);

/// Whether y lies on the path x + t dx up to rounding: every pair's distance at y within
/// `slack` of its distance at the path point nearest y.
bool on_path(const Eigen::VectorXd& x, const Eigen::VectorXd& dx, const Eigen::VectorXd& y,
             double slack);

class ContactStepMemory {
 public:
  /// The candidates of a swept search: every pair within `inflation` anywhere on x + t dx.
  void remember_path(const Eigen::VectorXd& x, const Eigen::VectorXd& dx, double inflation,
                     ContactCandidates candidates);
  /// Distance within which the remembered path candidates hold every pair at y (the
  /// inflation minus twice y's largest vertex offset from the path); −1 without a path.
  double path_coverage(const Eigen::VectorXd& y) const;
  const ContactCandidates& path_candidates() const { return path_.candidates; }
  /// Distance within which the remembered path candidates hold every pair at every point of
  /// the segment x + t dx, t in [0, 1], from the path's own start (−1 from any other x or
  /// without a path): the line search's trials along a curve are such segments, each close
  /// to a part of the first trial's.
  double segment_coverage(const Eigen::VectorXd& x, const Eigen::VectorXd& dx) const;

  /// A step the height-field certificate cleared of every pair within the band.
  void remember_certified_step(const Eigen::VectorXd& x, const Eigen::VectorXd& dx);
  bool on_certified_step(const Eigen::VectorXd& y, double slack) const;

  /// A step the relative-motion tree cleared at the band for the lists of broad-phase build
  /// `build`; it serves only while the lists are that build's.
  void remember_held_step(const Eigen::VectorXd& x, const Eigen::VectorXd& dx, int build);
  bool on_held_step(const Eigen::VectorXd& y, double slack, int build) const;

 private:
  struct Step {
    bool valid = false;
    Eigen::VectorXd x, dx;
  };
  struct Path : Step {
    double inflation = 0.0;
    ContactCandidates candidates;
  };
  Path path_;
  Step certified_;
  Step held_;
  int held_build_ = 0;
};

}  // namespace modalfold
