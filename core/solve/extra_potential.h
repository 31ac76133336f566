#pragma once
/// An energy term beyond the sheet's elements whose stencils change with the state, such as
/// self-contact. The static solver adds it to the objective, gradient and Hessian when it
/// reports itself active, and bounds every line-search step by max_step (continuous
/// collision detection). Full-DOF indexing: x[3 v + a].

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <cstddef>
#include <vector>

namespace modalfold {

class ExtraPotential {
 public:
  virtual ~ExtraPotential() = default;

  /// Called at the start of every Newton iteration (and once before a solve) with the
  /// current state: rebuilds candidate sets as needed. Returns whether the term is active
  /// (an inactive term costs nothing further).
  virtual bool update(const Eigen::VectorXd& x) = 0;
  virtual bool active() const = 0;

  /// Energy at x [J] (for line-search trial points too).
  virtual double energy(const Eigen::VectorXd& x) const = 0;

  /// Adds the gradient into `gradient` (3n) and Hessian entries (full indices, both
  /// triangles or upper only — the solver symmetrises by keeping row <= col) into `hessian`.
  virtual void add_derivatives(const Eigen::VectorXd& x, Eigen::VectorXd& gradient,
                               std::vector<Eigen::Triplet<double>>& hessian) const = 0;

  /// How many Hessian entries add_derivatives at x will emit: asked first, so that the
  /// solver can hold them against its memory limit before they are allocated
  /// (solve_memory.h). 0 = not known: the solver then checks the factor alone.
  virtual std::size_t hessian_entry_count(const Eigen::VectorXd& x) const {
    (void)x;
    return 0;
  }

  /// Largest t in (0, 1] such that the straight path x + s dx, s in [0, t], stays valid
  /// (no intersection, all distances positive).
  virtual double max_step(const Eigen::VectorXd& x, const Eigen::VectorXd& dx) const = 0;

  /// Smallest distance between non-adjacent primitives at the last update [m]
  /// (infinity when none is within reach of the term's checks).
  virtual double min_distance() const = 0;
};

}  // namespace modalfold
