#pragma once
/// Contact of a periodic cell with its translated images (docs/model.md#boundary-conditions), so
/// that a folding tessellation does not pass through its neighbours: the self-contact term
/// (self_contact_potential.h) on the cell's patch (periodic_patch.h: the cell and its 8
/// neighbours, welded at the seams, one pair of each translation class carrying a barrier),
/// whose positions follow the cell's, x_p = x_v + i a0 + j a1 with the current lattice: the
/// rest lattice when it is fixed, read off the partners (free_lattice.h) when it is free.
/// That map is linear in the cell's positions (affine for a fixed lattice), x_patch = T x + b,
/// so the term's gradient and Hessian are Tᵀ g and Tᵀ H T — on a free lattice T also
/// carries the lattice's reading, and the term pushes on the lattice unknowns. Its barrier,
/// CCD, bands, kAuto activation and far certificates are the patch's as a sheet of its own:
/// every state and straight step of the cell is a state and straight step of the patch.
///
/// Cost: the patch has 9 times the cell's primitives, and most pairs it measures or sweeps
/// are translates of one another: simple before fast (figures in docs/contact.md).
///
/// make_contact_potential (contact_potential.h) builds this term for a periodic sheet unless
/// ContactOptions::periodic_images is off. Mirror planes keep their half-space barrier on
/// the cell's own vertices (the patch's first ones).

#include <Eigen/Core>
#include <array>
#include <vector>

#include "core/contact/potentials/periodic_patch.h"
#include "core/contact/potentials/self_contact_potential.h"

namespace modalfold {

class PeriodicImageContact final : public ExtraPotential {
 public:
  /// `sheet` must be periodic.
  PeriodicImageContact(const Sheet& sheet, const ContactOptions& options,
                       ContactHessian hessian = ContactHessian::kAdaptive);

  bool update(const Eigen::VectorXd& x) override {
    return patch_contact_.update(patch_positions(x));
  }
  bool active() const override { return patch_contact_.active(); }
  double energy(const Eigen::VectorXd& x) const override {
    return patch_contact_.energy(patch_positions(x));
  }
  void add_derivatives(const Eigen::VectorXd& x, Eigen::VectorXd& gradient,
                       std::vector<Eigen::Triplet<double>>& hessian) const override;
  void add_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& gradient) const override;
  /// The patch's entries mapped by Tᵀ · T (each to as many pairs of cell vertices as its
  /// rows and columns have sources), and the patch's own list beside them.
  std::size_t hessian_entry_count(const Eigen::VectorXd& x) const override;
  double max_step(const Eigen::VectorXd& x, const Eigen::VectorXd& dx) const override {
    return patch_contact_.max_step(patch_positions(x), patch_displacement(dx));
  }
  double min_distance() const override { return patch_contact_.min_distance(); }
  PotentialAdaptation adaptation() const override { return patch_contact_.adaptation(); }
  void restore(const PotentialAdaptation& adaptation) override {
    patch_contact_.restore(adaptation);
  }

  const PeriodicPatch& patch() const { return patch_; }
  /// The term on the patch (its state: κ, d̂, constraints in patch vertices).
  const SelfContactPotential& patch_contact() const { return patch_contact_; }
  /// T x + b: the patch's positions for the cell's positions x.
  Eigen::VectorXd patch_positions(const Eigen::VectorXd& x) const;
  /// T dx.
  Eigen::VectorXd patch_displacement(const Eigen::VectorXd& dx) const;

 private:
  /// One entry of a row block of T: patch vertex ← weight × cell vertex (all three axes).
  struct Source {
    int vertex = -1;
    double weight = 1.0;
  };

  /// gradient += Tᵀ patch_gradient.
  void add_to_cell(const Eigen::VectorXd& patch_gradient, Eigen::VectorXd& gradient) const;

  PeriodicPatch patch_;
  std::vector<std::vector<Source>> sources_;  ///< per patch vertex: its block row of T
  std::vector<Eigen::Vector3d> offsets_;      ///< per patch vertex: b (0 on a free lattice)
  SelfContactPotential patch_contact_;
};

}  // namespace modalfold
