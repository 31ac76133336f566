#pragma once
/// What a sheet is made of, before anything is assembled: mesh, material, bending model,
/// boundary conditions. The scene library fills this from the proto; core validates it once
/// when building a Sheet.

#include <optional>
#include <variant>
#include <vector>

#include "core/material/material.h"
#include "core/mesh/triangle_mesh.h"

namespace modalfold {

enum class BendingModel {
  kHinge,          ///< dihedral hinges (Grinspun et al. 2003), docs/model.md#hinge-bending
  kShapeOperator,  ///< discrete shape operators (Gingold et al. 2004),
                   ///< docs/model.md#shape-operator-bending
};

/// One pinned vertex: the listed axes (x=0, y=1, z=2) are held at their reference values.
struct VertexPin {
  int vertex = -1;
  bool axis[3] = {true, true, true};
};

/// A unit cell whose opposite boundaries are identified through two lattice vectors.
/// Partners are found by translation within `tolerance`.
struct PeriodicBoundary {
  Eigen::Vector3d lattice_vector_0 = Eigen::Vector3d::Zero();  ///< [m], at rest
  Eigen::Vector3d lattice_vector_1 = Eigen::Vector3d::Zero();  ///< [m], at rest
  double tolerance = 0.0;  ///< [m]; 0 = 1e-6 × mean edge length
  /// The lattice vectors are unknowns of equilibrium solves (free_lattice.h), so the cell
  /// can contract or shear as it folds; false holds them at rest. Modes always use the rest
  /// lattice. Not combinable with mirror planes or pins on seam vertices.
  bool free_lattice = false;
};

/// The sheet is one part of a symmetric whole, mirrored across this plane. The normal must
/// be a coordinate axis (vertices on the plane slide in it by holding one Cartesian DOF).
struct MirrorPlane {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();
};

/// A clamped edge: its vertices are held on every axis and so is the sheet's rotation about
/// the edge, which pins alone leave free (a hinged support). `vertices` are the vertices on
/// the edge's line; the mesh edges between two of them must be boundary edges of the sheet
/// (neither periodic seams nor on mirror planes), and there must be at least one.
/// boundary_setup.h says how the rotation is held.
struct ClampedEdge {
  std::vector<int> vertices;
};

struct BoundaryConditions {
  std::vector<VertexPin> pins;
  std::optional<PeriodicBoundary> periodic;
  std::vector<MirrorPlane> mirror_planes;  ///< at most 4
  std::vector<ClampedEdge> clamped_edges;
  bool empty() const {
    return pins.empty() && !periodic && mirror_planes.empty() && clamped_edges.empty();
  }
};

using Material = std::variant<IsotropicMaterial, OrthotropicMaterial>;

struct SheetSpec {
  TriangleMesh mesh;  ///< reference (rest) configuration; need not be flat
  Material material = IsotropicMaterial{};
  BendingModel bending = BendingModel::kHinge;
  BoundaryConditions boundary;
};

}  // namespace modalfold
