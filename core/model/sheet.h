#pragma once
/// A sheet: mesh + material + bending model + boundary conditions, with everything the
/// energies need precomputed once at the reference state (rest frames, areas, stiffnesses,
/// stencils, rest strains, lumped mass). Immutable after create(); cheap to share by const&.
///
/// DOF layout, written down once: positions are one flat vector x of size 3n,
/// x[3 v + a] = coordinate a (0 = x, 1 = y, 2 = z) of mesh vertex v.
/// Rest strains are one flat vector: hinge model, rest angle per hinge (topology().hinges
/// order) [rad]; shape-operator model, 3 per face [S00, S11, S01] in the face's material
/// frame [1/m].

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <vector>

#include "core/common/status.h"
#include "core/material/material.h"
#include "core/mesh/mesh_topology.h"
#include "core/model/dof_map.h"
#include "core/model/energy_split.h"
#include "core/model/free_lattice.h"
#include "core/model/sheet_spec.h"

namespace modalfold {

struct SheetElements;  // per-element precomputed data, see sheet_elements.h

class Sheet {
 public:
  /// Validates material, boundary conditions and the model/material combination
  /// (orthotropic needs the shape-operator model); the mesh must already be validated.
  static StatusOr<Sheet> create(SheetSpec spec);

  const TriangleMesh& mesh() const { return spec_.mesh; }
  const SheetSpec& spec() const { return spec_; }
  const MeshTopology& topology() const { return topology_; }
  const MaterialConstants& material() const { return material_; }
  BendingModel bending() const { return spec_.bending; }
  const SheetElements& elements() const { return *elements_; }

  int vertex_count() const { return spec_.mesh.vertex_count(); }
  int dof_count() const { return 3 * vertex_count(); }
  /// Number of rest-strain values (hinges, or 3 per face).
  int strain_count() const { return static_cast<int>(reference_rest_strains_.size()); }

  const Eigen::VectorXd& reference_positions() const { return reference_positions_; }
  /// Rest strains of the reference configuration (theta of X, or S of X).
  const Eigen::VectorXd& reference_rest_strains() const { return reference_rest_strains_; }
  /// Lumped mass per DOF (rho h A / 3 per vertex, repeated for x, y, z) [kg].
  const Eigen::VectorXd& lumped_mass() const { return lumped_mass_; }

  /// DOFs held fixed by the solver: the boundary conditions' (pins, plane-normal DOFs on
  /// mirror planes) plus as many as remove the rigid motions the conditions leave — on a free
  /// sheet 6 DOFs on the 3 corners of the triangle nearest the centroid
  /// (docs/model.md#equilibrium-solve).
  const std::vector<int>& fixed_dofs() const { return fixed_dofs_; }
  /// Number of DOFs fixed only to remove rigid motion (0 to 6).
  int rigid_dofs_eliminated() const { return rigid_dofs_eliminated_; }
  bool rigid_motion_eliminated() const { return rigid_dofs_eliminated_ > 0; }
  /// Unknowns of the equilibrium solver (boundary conditions + rigid elimination; the 3
  /// lattice unknowns last under a free lattice).
  const DofMap& solver_dofs() const { return solver_dofs_; }
  /// Unknowns of the modal analysis (boundary conditions only: rigid modes stay; the lattice
  /// at rest even when free).
  const DofMap& mode_dofs() const { return mode_dofs_; }

  double mean_edge_length() const { return mean_edge_length_; }
  /// Characteristic bending force [N]: bending stiffness / mean edge length. Convergence
  /// tests are relative to it so that they do not depend on units or modulus.
  double force_scale() const { return force_scale_; }
  /// Characteristic membrane force [N]: h C00 · mean edge length. Round-off in membrane
  /// stresses is relative to it, which floors any attainable residual on very thin sheets.
  double membrane_force_scale() const { return membrane_force_scale_; }

  /// Energy by kind at positions x with the given rest strains.
  EnergySplit energy(const Eigen::VectorXd& x, const Eigen::VectorXd& rest_strains) const;
  /// Signed dihedral angle of every hinge at x [rad].
  Eigen::VectorXd hinge_angles(const Eigen::VectorXd& x) const;
  /// Largest absolute principal Green strain of every face at x.
  Eigen::VectorXd face_in_plane_strain(const Eigen::VectorXd& x) const;
  /// The periodic lattice at x: read from the partners under a free lattice, the rest
  /// lattice otherwise; none without periodic conditions.
  std::optional<LatticeVectors> lattice_vectors(const Eigen::VectorXd& x) const;

 private:
  Sheet() = default;
  SheetSpec spec_;
  MeshTopology topology_;
  MaterialConstants material_;
  std::shared_ptr<const SheetElements> elements_;
  Eigen::VectorXd reference_positions_;
  Eigen::VectorXd reference_rest_strains_;
  Eigen::VectorXd lumped_mass_;
  std::vector<int> fixed_dofs_;
  int rigid_dofs_eliminated_ = 0;
  DofMap solver_dofs_;
  DofMap mode_dofs_;
  double mean_edge_length_ = 0.0;
  double force_scale_ = 0.0;
  double membrane_force_scale_ = 0.0;
};

}  // namespace modalfold
