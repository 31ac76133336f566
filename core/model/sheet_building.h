#pragma once
/// The steps of Sheet::create (sheet.h) that build the sheet's elements from its mesh,
/// material and boundary set-up, each a function of its own. They run in this order: the
/// mean edge length, the membrane elements with the lumped mass, the hinges, and (for the
/// shape-operator model) the shape-operator elements; build_sheet_elements runs the element
/// steps, check_thin_sheet refuses a sheet that is not thin.

#include <Eigen/Core>
#include <memory>

#include "core/common/status.h"
#include "core/material/material.h"
#include "core/mesh/mesh_topology.h"
#include "core/mesh/triangle_mesh.h"
#include "core/model/boundary_setup.h"
#include "core/model/sheet_elements.h"
#include "core/model/sheet_spec.h"

namespace modalfold {

/// Mean rest length of the mesh's edges [m] (0 for a mesh without edges).
double mean_rest_edge_length(const TriangleMesh& mesh, const MeshTopology& topology);

/// One membrane element and material frame per face, appended to `elements`, and each
/// face's lumped mass, ρ h A / 3 per corner, added to `lumped_mass` (3n, per DOF).
void add_membrane_elements(const TriangleMesh& mesh, const MaterialConstants& material,
                           SheetElements& elements, Eigen::VectorXd& lumped_mass);

/// The mesh's hinges, then those the boundary conditions add across seams and mirror planes
/// (weighted by their share), appended to `elements`. Needs the membrane elements' areas.
void add_hinge_elements(const TriangleMesh& mesh, const MeshTopology& topology,
                        const MaterialConstants& material, const BoundarySetup& boundary,
                        SheetElements& elements);

/// One shape-operator element per face, with the flaps the boundary set-up completed,
/// appended to `elements`. Needs the face frames.
void add_shape_operator_elements(const TriangleMesh& mesh, const MaterialConstants& material,
                                 const BoundarySetup& boundary, SheetElements& elements);

/// The shape operators [S00, S11, S01] of every face at positions x (3 per face, in each
/// face's material frame): the rest strains of the shape-operator model at the rest state.
Eigen::VectorXd shape_operator_strains(const SheetElements& elements, const Eigen::VectorXd& x);

/// The sheet's elements: the boundary set-up's images and lattice, the stiffness matrices, and
/// the membrane, hinge and (for `bending` = shape operator) shape-operator elements. Adds each
/// face's lumped mass to `lumped_mass` (3n, per DOF).
std::shared_ptr<SheetElements> build_sheet_elements(
    const TriangleMesh& mesh, const MeshTopology& topology, const MaterialConstants& material,
    const BoundarySetup& boundary, BendingModel bending, Eigen::VectorXd& lumped_mass);

/// INVALID_ARGUMENT unless the material's thickness is below the mesh's bounding-box
/// diagonal (a thicker "sheet" is a unit mistake, not a shell).
Status check_thin_sheet(const MaterialConstants& material, const TriangleMesh& mesh);

}  // namespace modalfold
