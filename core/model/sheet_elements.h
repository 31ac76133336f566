#pragma once
/// Per-element rest data of a sheet, precomputed once by Sheet::create.
///
/// Stencil entries are vertex codes: code = v + n · image, with v a mesh vertex, n the vertex
/// count and image an index into `images` (0 = the vertex itself). An image is an affine copy
/// A x_v + b of a vertex: a periodic partner translated by a lattice vector, or a vertex
/// mirrored across a symmetry plane. -1 marks an absent flap of a boundary triangle
/// (shape-operator model).

#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include "core/energy/membrane_stvk.h"
#include "core/energy/shape_operator_bending.h"
#include "core/model/free_lattice.h"

namespace modalfold {

struct VertexImage {
  Eigen::Matrix3d linear = Eigen::Matrix3d::Identity();  ///< A
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();      ///< b [m] (at rest when follows_lattice)
  bool pure_translation = true;                          ///< A = I
  /// A periodic image under a free lattice: x_v + i a0(x) + j a1(x) with the current lattice
  /// (free_lattice.h) instead of the fixed offset; (i, j) = lattice_offset.
  bool follows_lattice = false;
  std::array<int, 2> lattice_offset = {0, 0};
};

struct MembraneElement {
  std::array<int, 3> vertices;
  MembraneRest rest;
};

struct HingeElement {
  std::array<int, 4> vertices;  ///< codes [edge_v0 edge_v1 flap0 flap1], dihedral_angle.h order
  double weight = 0.0;          ///< k of hinge_bending.h [J]
};

struct ShapeOperatorElement {
  std::array<int, 6> vertices;  ///< [v0 v1 v2 f0 f1 f2]; fᵢ = -1 on a boundary edge
  ShapeOperatorRest rest;
};

struct SheetElements {
  int vertex_count = 0;
  std::vector<VertexImage> images = {VertexImage{}};
  /// Set when the periodic lattice is free: how images read the current lattice.
  std::optional<FreeLattice> free_lattice;
  /// Per vertex: the vertex it is identified with across periodic seams (itself if none) and
  /// its lattice offset (i, j) from it, x_v = x_r + i a0 + j a1 ((0, 0) without periodic
  /// conditions).
  std::vector<int> periodic_representative;
  std::vector<std::array<int, 2>> lattice_offset;
  std::vector<MembraneElement> membrane;
  /// Always built: fold angles are reported for both models; energy only for the hinge model.
  std::vector<HingeElement> hinges;
  /// Built for the shape-operator model only.
  std::vector<ShapeOperatorElement> shape_operators;
  Eigen::Matrix3d membrane_stiffness;  ///< h C [N/m]
  Eigen::Matrix3d bending_stiffness;   ///< C [Pa]
  /// Orthonormal material frame (d0, d1) of each face in its rest plane.
  std::vector<std::array<Eigen::Vector3d, 2>> face_frames;
};

}  // namespace modalfold
