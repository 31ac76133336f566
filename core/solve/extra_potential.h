#pragma once
/// An energy term beyond the sheet's elements whose stencils change with the state, such as
/// self-contact. The static solver adds it to the objective, gradient and Hessian when it
/// reports itself active, and bounds every line-search step by max_step (continuous
/// collision detection). Full-DOF indexing: x[3 v + a].
///
/// Hessian contract: add_derivatives emits the **upper triangle in full-DOF indices**
/// (upper_hessian_entries.h): each symmetric pair (i, j), i < j, once as (i, j), each diagonal
/// entry as (i, i). Never both triangles: an off-diagonal triplet stands for its mirror too,
/// so a term emitting both would count its off-diagonal entries twice. The consumer maps the
/// triplets to the solve's unknowns itself (MergedHessian: swapped where the reduced indices
/// come out reversed, doubled where both DOFs are one unknown).

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <cstddef>
#include <vector>

#include "core/solve/upper_hessian_entries.h"

namespace modalfold {

/// What a term adapts to the states its updates see, beyond the state itself: self-contact's
/// barrier stiffness κ, raised while the closest pair keeps closing (barrier.h), and the
/// distance that rule compares the next update's with.
struct PotentialAdaptation {
  double stiffness = 0.0;
  double previous_min_distance = 0.0;
};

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

  /// Adds the gradient into `gradient` (3n) and the Hessian's upper-triangle entries (full
  /// indices, row <= col: the contract above) into `hessian`.
  virtual void add_derivatives(const Eigen::VectorXd& x, Eigen::VectorXd& gradient,
                               std::vector<Eigen::Triplet<double>>& hessian) const = 0;

  /// Adds the gradient alone into `gradient` (3n): the same values as add_derivatives', for
  /// the line search's force checks, which have no use for a Hessian.
  virtual void add_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& gradient) const = 0;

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

  /// The adaptation as it is now, and back to one taken earlier: a continuation that returns
  /// to its last accepted state after a failed solve restores that state's, so the state is
  /// again an equilibrium of the problem solved next (a stiffness raised on the failed path
  /// would make the return a solve of its own). A term that adapts nothing keeps the defaults.
  virtual PotentialAdaptation adaptation() const { return {}; }
  virtual void restore(const PotentialAdaptation& adaptation) { (void)adaptation; }
};

}  // namespace modalfold
