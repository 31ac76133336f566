#pragma once
/// An ExtraPotential that forwards to another and adds up the wall time spent inside it, so
/// that a run can report what its contact term cost (StepRecord::contact_seconds) measured
/// within the run itself: the difference of two separate timings drowns in the load of a
/// shared machine, a share measured in one run does not.

#include <chrono>

#include "core/solve/extra_potential.h"

namespace modalfold {

class TimedExtraPotential final : public ExtraPotential {
 public:
  explicit TimedExtraPotential(ExtraPotential& inner) : inner_(inner) {}

  bool update(const Eigen::VectorXd& x) override {
    return timed([&] { return inner_.update(x); });
  }
  bool active() const override { return inner_.active(); }
  double energy(const Eigen::VectorXd& x) const override {
    return timed([&] { return inner_.energy(x); });
  }
  void add_derivatives(const Eigen::VectorXd& x, Eigen::VectorXd& gradient,
                       std::vector<Eigen::Triplet<double>>& hessian) const override {
    timed([&] {
      inner_.add_derivatives(x, gradient, hessian);
      return 0;
    });
  }
  void add_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& gradient) const override {
    timed([&] {
      inner_.add_gradient(x, gradient);
      return 0;
    });
  }
  std::size_t hessian_entry_count(const Eigen::VectorXd& x) const override {
    return timed([&] { return inner_.hessian_entry_count(x); });
  }
  double max_step(const Eigen::VectorXd& x, const Eigen::VectorXd& dx) const override {
    return timed([&] { return inner_.max_step(x, dx); });
  }
  double min_distance() const override { return inner_.min_distance(); }
  PotentialAdaptation adaptation() const override { return inner_.adaptation(); }
  void restore(const PotentialAdaptation& adaptation) override { inner_.restore(adaptation); }

  /// Wall seconds spent inside the inner term so far.
  double seconds() const { return seconds_; }

 private:
  template <typename F>
  auto timed(F&& f) const -> decltype(f()) {
    const auto start = std::chrono::steady_clock::now();
    auto result = f();
    seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
  }

  ExtraPotential& inner_;
  mutable double seconds_ = 0.0;
};

}  // namespace modalfold
