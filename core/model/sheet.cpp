#include "core/model/sheet.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "core/energy/dihedral_angle.h"
#include "core/energy/hinge_bending.h"
#include "core/energy/membrane_stvk.h"
#include "core/energy/shape_operator_bending.h"
#include "core/model/boundary_setup.h"
#include "core/model/sheet_assembler.h"
#include "core/model/sheet_building.h"
#include "core/model/sheet_elements.h"
#include "core/model/stencil_gather.h"

namespace modalfold {
namespace {

/// Below this |sin| between the material direction and the face normal, the projected
/// direction is ill-defined and the face's first edge is used instead.
constexpr double kMinProjectedDirection = 1e-6;
/// Singular values of the (O(1)-scaled) rigid-motion constraint matrix below this count as zero.
constexpr double kRigidConstraintTolerance = 1e-9;
/// An admissible rigid motion is a zero-energy mode when its stiffness is below this
/// fraction of the mean Hessian diagonal (round-off is ~1e-16 of it; the bending stiffness of
/// the thinnest supported sheet is still ~1e-8 of it).
constexpr double kZeroEnergyTolerance = 1e-11;
/// Stiffness and mass scales the solvers can carry: the eigen solver and the factorization
/// square and sum Hessian entries, masses and their ratio (eigenvalues), so each must stay
/// well inside double's 1e±308, with room for sums over a mesh's entries.
constexpr double kRepresentableScale = 1e100;

bool representable(double scale) {
  return std::isfinite(scale) && scale >= 1.0 / kRepresentableScale && scale <= kRepresentableScale;
}

std::string scientific(double value) { return fmt::format("{:.3g}", value); }

/// The material on this mesh must give stiffness, mass and eigenvalue scales the solvers can
/// represent (a modulus of 1e300 Pa, say, overflows the eigen solver; the message says which).
Status check_representable_scales(double membrane_stiffness, double bending_force,
                                  double vertex_mass) {
  auto out_of_range = [](const std::string& what, double value) {
    return invalid_argument(
        "material: " + what + " is " + scientific(value) + ", outside [" +
        scientific(1.0 / kRepresentableScale) + ", " + scientific(kRepresentableScale) +
        "], the range the solvers carry in double precision (check the units of "
        "youngs_modulus, thickness and density)");
  };
  if (!representable(membrane_stiffness))
    return out_of_range("the membrane stiffness t Y [N/m]", membrane_stiffness);
  if (!representable(bending_force))
    return out_of_range("the bending force scale [N]", bending_force);
  if (!representable(vertex_mass))
    return out_of_range("the mean lumped vertex mass [kg]", vertex_mass);
  const double eigenvalue = membrane_stiffness / vertex_mass;
  if (!representable(eigenvalue))
    return out_of_range("the stiffness-to-mass scale [1/s^2]", eigenvalue);
  return {};
}

Eigen::Vector3d rest_vertex(const TriangleMesh& mesh, int v) {
  return mesh.vertices.row(v).transpose();
}

std::array<Eigen::Vector3d, 2> material_frame(const Eigen::Vector3d& X0, const Eigen::Vector3d& X1,
                                              const Eigen::Vector3d& X2, double angle) {
  const Eigen::Vector3d normal = (X1 - X0).cross(X2 - X0).normalized();
  const Eigen::Vector3d direction(std::cos(angle), std::sin(angle), 0.0);
  Eigen::Vector3d d0 = direction - direction.dot(normal) * normal;
  if (d0.norm() < kMinProjectedDirection) d0 = X1 - X0;
  d0.normalize();
  return {d0, normal.cross(d0)};
}

/// The 6 DOFs that remove rigid motion: a full corner, two coordinates of a second corner
/// and one of the third, on the face nearest the centroid. Among the corner orders, the one
/// whose constraint matrix on rigid motions is best conditioned wins.
std::vector<int> rigid_elimination_dofs(const TriangleMesh& mesh) {
  const Eigen::RowVector3d centroid = mesh.vertices.colwise().mean();
  int best_face = 0;
  double best_distance = std::numeric_limits<double>::infinity();
  for (int f = 0; f < mesh.face_count(); ++f) {
    Eigen::RowVector3d c = Eigen::RowVector3d::Zero();
    for (int k = 0; k < 3; ++k) c += mesh.vertices.row(mesh.faces(f, k));
    const double d = (c / 3.0 - centroid).squaredNorm();
    if (d < best_distance) {
      best_distance = d;
      best_face = f;
    }
  }
  std::array<int, 3> corners = {mesh.faces(best_face, 0), mesh.faces(best_face, 1),
                                mesh.faces(best_face, 2)};
  std::sort(corners.begin(), corners.end());
  std::vector<int> best;
  double best_conditioning = -1.0;
  do {
    const Eigen::Vector3d a = rest_vertex(mesh, corners[0]);
    const Eigen::Vector3d b = rest_vertex(mesh, corners[1]);
    const Eigen::Vector3d c = rest_vertex(mesh, corners[2]);
    const Eigen::Vector3d ab = b - a;
    const Eigen::Vector3d normal = ab.cross(c - a);
    int along;
    ab.cwiseAbs().maxCoeff(&along);
    int across;
    normal.cwiseAbs().maxCoeff(&across);
    std::vector<int> dofs = {3 * corners[0], 3 * corners[0] + 1, 3 * corners[0] + 2};
    for (int k = 0; k < 3; ++k) {
      if (k != along) dofs.push_back(3 * corners[1] + k);
    }
    dofs.push_back(3 * corners[2] + across);
    // Rows: fixed DOFs; columns: 3 translations and 3 infinitesimal rotations.
    Eigen::Matrix<double, 6, 6> constraint;
    for (int row = 0; row < 6; ++row) {
      const int v = dofs[row] / 3, axis = dofs[row] % 3;
      const Eigen::Vector3d p = rest_vertex(mesh, v) - a;
      for (int t = 0; t < 3; ++t) constraint(row, t) = axis == t ? 1.0 : 0.0;
      for (int r = 0; r < 3; ++r) {
        Eigen::Vector3d omega = Eigen::Vector3d::Zero();
        omega[r] = 1.0;
        constraint(row, 3 + r) = omega.cross(p)[axis];
      }
    }
    Eigen::JacobiSVD<Eigen::Matrix<double, 6, 6>> svd(constraint);
    const double conditioning = svd.singularValues()(5) / svd.singularValues()(0);
    if (conditioning > best_conditioning) {
      best_conditioning = conditioning;
      best = dofs;
    }
  } while (std::next_permutation(corners.begin(), corners.end()));
  std::sort(best.begin(), best.end());
  return best;
}

/// With boundary conditions, the rigid motions left to eliminate are those the conditions
/// admit (fixed DOFs do not move, identified DOFs move alike) AND that cost no energy — a
/// rotation about a mirror plane's line is admissible but bends the mirrored hinges. Each is
/// removed by fixing one DOF, chosen by pivoted QR so that the fixed set pins them down.
std::vector<int> constrained_rigid_elimination_dofs(const Sheet& sheet,
                                                    const std::vector<int>& representative) {
  const DofMap& dofs = sheet.mode_dofs();
  const Eigen::VectorXd& X = sheet.reference_positions();
  const int n = sheet.vertex_count();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int v = 0; v < n; ++v) centroid += X.segment<3>(3 * v);
  centroid /= n;
  double radius = 0.0;
  for (int v = 0; v < n; ++v) radius = std::max(radius, (X.segment<3>(3 * v) - centroid).norm());
  // Rigid basis with rotations scaled by the sheet's radius, so all columns are O(1).
  Eigen::MatrixXd rigid = Eigen::MatrixXd::Zero(3 * n, 6);
  for (int v = 0; v < n; ++v) {
    const Eigen::Vector3d p = (X.segment<3>(3 * v) - centroid) / radius;
    for (int k = 0; k < 3; ++k) {
      rigid(3 * v + k, k) = 1.0;
      rigid.block<3, 1>(3 * v, 3 + k) = Eigen::Vector3d::Unit(k).cross(p);
    }
  }
  std::vector<int> constraint_rows;
  std::vector<int> constraint_partner;
  for (int d = 0; d < 3 * n; ++d) {
    if (dofs.reduced_index(d) < 0) {
      constraint_rows.push_back(d);
      constraint_partner.push_back(-1);
    } else if (representative[d] != d) {
      constraint_rows.push_back(d);
      constraint_partner.push_back(representative[d]);
    }
  }
  Eigen::MatrixXd admissible = Eigen::MatrixXd::Identity(6, 6);
  if (!constraint_rows.empty()) {
    Eigen::MatrixXd D(constraint_rows.size(), 6);
    for (size_t r = 0; r < constraint_rows.size(); ++r) {
      D.row(r) = rigid.row(constraint_rows[r]);
      if (constraint_partner[r] >= 0) D.row(r) -= rigid.row(constraint_partner[r]);
    }
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(D, Eigen::ComputeFullV);
    const Eigen::VectorXd sigma = svd.singularValues();
    int rank = 0;
    for (int i = 0; i < sigma.size(); ++i) rank += sigma[i] > kRigidConstraintTolerance;
    admissible = svd.matrixV().rightCols(6 - rank);
  }
  if (admissible.cols() == 0) return {};
  SheetAssembler assembler(sheet, dofs);
  Evaluation evaluation;
  assembler.evaluate(X, sheet.reference_rest_strains(), false, true, evaluation);
  const SparseUpper& K = evaluation.hessian;
  Eigen::MatrixXd N(dofs.free_count(), admissible.cols());
  for (int k = 0; k < admissible.cols(); ++k)
    N.col(k) = dofs.restrict_vector(rigid * admissible.col(k));
  const Eigen::MatrixXd KN = K.selfadjointView<Eigen::Upper>() * N;
  const Eigen::MatrixXd Q = N.transpose() * KN;
  const Eigen::MatrixXd G = N.transpose() * N;
  const double stiffness_scale = K.diagonal().cwiseAbs().mean();
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eigen(Q, G);
  std::vector<int> zero_energy;
  for (int i = 0; i < eigen.eigenvalues().size(); ++i) {
    if (std::abs(eigen.eigenvalues()[i]) <= kZeroEnergyTolerance * stiffness_scale)
      zero_energy.push_back(i);
  }
  if (zero_energy.empty()) return {};
  Eigen::MatrixXd Z(N.rows(), zero_energy.size());
  for (size_t i = 0; i < zero_energy.size(); ++i)
    Z.col(i) = N * eigen.eigenvectors().col(zero_energy[i]);
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Z.transpose());
  std::vector<int> reduced_to_full(dofs.free_count(), -1);
  for (int d = 0; d < 3 * n; ++d) {
    if (dofs.reduced_index(d) >= 0 && representative[d] == d)
      reduced_to_full[dofs.reduced_index(d)] = d;
  }
  std::vector<int> fixed;
  for (size_t i = 0; i < zero_energy.size(); ++i)
    fixed.push_back(reduced_to_full[qr.colsPermutation().indices()[i]]);
  std::sort(fixed.begin(), fixed.end());
  return fixed;
}

}  // namespace

double mean_rest_edge_length(const TriangleMesh& mesh, const MeshTopology& topology) {
  double total_length = 0.0;
  for (const auto& edge : topology.edges) {
    total_length += (rest_vertex(mesh, edge[1]) - rest_vertex(mesh, edge[0])).norm();
  }
  return total_length / static_cast<double>(std::max<size_t>(1, topology.edges.size()));
}

void add_membrane_elements(const TriangleMesh& mesh, const MaterialConstants& material,
                           SheetElements& elements, Eigen::VectorXd& lumped_mass) {
  const MaterialConstants& mc = material;
  for (int f = 0; f < mesh.face_count(); ++f) {
    const std::array<int, 3> v = {mesh.faces(f, 0), mesh.faces(f, 1), mesh.faces(f, 2)};
    const auto frame = material_frame(rest_vertex(mesh, v[0]), rest_vertex(mesh, v[1]),
                                      rest_vertex(mesh, v[2]), mc.direction_angle);
    elements.face_frames.push_back(frame);
    MembraneElement element{v, membrane_rest(rest_vertex(mesh, v[0]), rest_vertex(mesh, v[1]),
                                             rest_vertex(mesh, v[2]), frame[0], frame[1])};
    const double vertex_mass = mc.density * mc.thickness * element.rest.area / 3.0;
    for (int k = 0; k < 3; ++k) lumped_mass.segment<3>(3 * v[k]).array() += vertex_mass;
    elements.membrane.push_back(element);
  }
}

void add_hinge_elements(const TriangleMesh& mesh, const MeshTopology& topology,
                        const MaterialConstants& material, const BoundarySetup& boundary,
                        SheetElements& elements) {
  const MaterialConstants& mc = material;
  auto face_area = [&](int f) { return elements.membrane[static_cast<size_t>(f)].rest.area; };
  for (const Hinge& h : topology.hinges) {
    const double length = (rest_vertex(mesh, h.edge_v1) - rest_vertex(mesh, h.edge_v0)).norm();
    elements.hinges.push_back(
        {{h.edge_v0, h.edge_v1, h.flap0, h.flap1},
         hinge_weight(mc.hinge_stiffness, length, face_area(h.face0), face_area(h.face1))});
  }
  // Hinges across periodic or mirror boundaries: the far face is an image of a real face of
  // the same area.
  for (size_t extra = 0; extra < boundary.extra_hinges.size(); ++extra) {
    const auto& codes = boundary.extra_hinges[extra];
    const double length = (rest_vertex(mesh, codes[1]) - rest_vertex(mesh, codes[0])).norm();
    const int n = mesh.vertex_count();
    auto far_face_area = [&]() {
      // The face of the ghost flap is congruent to a real face: (edge ends' partners, flap).
      const Eigen::Vector3d a = rest_vertex(mesh, codes[0]), b = rest_vertex(mesh, codes[1]);
      const int flap = codes[3] % n;
      const VertexImage& image = elements.images[codes[3] / n];
      const Eigen::Vector3d f = image.linear * rest_vertex(mesh, flap) + image.offset;
      return 0.5 * (b - a).cross(f - a).norm();
    };
    const double near_area =
        0.5 * (rest_vertex(mesh, codes[1]) - rest_vertex(mesh, codes[0]))
                  .cross(rest_vertex(mesh, codes[2]) - rest_vertex(mesh, codes[0]))
                  .norm();
    elements.hinges.push_back(
        {codes, boundary.extra_hinge_shares[extra] *
                    hinge_weight(mc.hinge_stiffness, length, near_area, far_face_area())});
  }
}

void add_shape_operator_elements(const TriangleMesh& mesh, const MaterialConstants& material,
                                 const BoundarySetup& boundary, SheetElements& elements) {
  for (int f = 0; f < mesh.face_count(); ++f) {
    ShapeOperatorElement element;
    std::array<bool, 3> has_flap;
    for (int i = 0; i < 3; ++i) {
      element.vertices[i] = mesh.faces(f, i);
      element.vertices[3 + i] = boundary.face_flaps[f][i];
      has_flap[i] = element.vertices[3 + i] >= 0;
    }
    const auto& frame = elements.face_frames[f];
    element.rest = shape_operator_rest(
        rest_vertex(mesh, element.vertices[0]), rest_vertex(mesh, element.vertices[1]),
        rest_vertex(mesh, element.vertices[2]), frame[0], frame[1], material.thickness, has_flap);
    elements.shape_operators.push_back(element);
  }
}

Eigen::VectorXd shape_operator_strains(const SheetElements& elements, const Eigen::VectorXd& x) {
  Eigen::VectorXd strains(3 * static_cast<Eigen::Index>(elements.shape_operators.size()));
  for (size_t f = 0; f < elements.shape_operators.size(); ++f) {
    const auto& e = elements.shape_operators[f];
    strains.segment<3>(3 * static_cast<Eigen::Index>(f)) =
        shape_operator(gather_positions<6>(elements, x, e.vertices), e.rest);
  }
  return strains;
}

std::shared_ptr<SheetElements> build_sheet_elements(
    const TriangleMesh& mesh, const MeshTopology& topology, const MaterialConstants& material,
    const BoundarySetup& boundary, BendingModel bending, Eigen::VectorXd& lumped_mass) {
  const MaterialConstants& mc = material;
  auto elements = std::make_shared<SheetElements>();
  elements->vertex_count = mesh.vertex_count();
  elements->images = boundary.images;
  elements->free_lattice = boundary.free_lattice;
  elements->periodic_representative.resize(mesh.vertex_count());
  for (int v = 0; v < mesh.vertex_count(); ++v)
    elements->periodic_representative[v] = boundary.representative[3 * v] / 3;
  elements->lattice_offset = boundary.lattice_offset;
  elements->membrane_stiffness = mc.thickness * mc.plane_stress;
  elements->bending_stiffness = mc.plane_stress;
  add_membrane_elements(mesh, mc, *elements, lumped_mass);
  add_hinge_elements(mesh, topology, mc, boundary, *elements);
  if (bending == BendingModel::kShapeOperator) {
    add_shape_operator_elements(mesh, mc, boundary, *elements);
  }
  return elements;
}

Status check_thin_sheet(const MaterialConstants& material, const TriangleMesh& mesh) {
  const double size = mesh.bounding_box_diagonal();
  if (!(material.thickness < size)) {
    return invalid_argument("material.thickness: " + scientific(material.thickness) +
                            " m is not below the sheet's size " + scientific(size) +
                            " m (bounding-box diagonal): not a thin sheet (check the units of "
                            "the thickness and of the mesh)");
  }
  return {};
}

StatusOr<Sheet> Sheet::create(SheetSpec spec) {
  if (spec.mesh.vertex_count() == 0 || spec.mesh.face_count() == 0) {
    return invalid_argument("mesh: empty (need at least one triangle)");
  }
  auto material = std::visit([](const auto& m) { return derive_constants(m); }, spec.material);
  if (!material.ok()) return material.status();
  if (!material->isotropic && spec.bending == BendingModel::kHinge) {
    return invalid_argument(
        "bending: an orthotropic material needs the shape_operator bending model (hinges see only "
        "mean curvature)");
  }
  Sheet sheet;
  sheet.spec_ = std::move(spec);
  sheet.material_ = *material;
  const TriangleMesh& mesh = sheet.spec_.mesh;
  sheet.topology_ = build_topology(mesh);
  sheet.reference_positions_ = flatten(mesh.vertices);
  const MaterialConstants& mc = sheet.material_;
  sheet.mean_edge_length_ = mean_rest_edge_length(mesh, sheet.topology_);
  const double bending_modulus =
      std::pow(mc.thickness, 3) / 24.0 * std::max(mc.plane_stress(0, 0), mc.plane_stress(1, 1));
  auto boundary =
      setup_boundary(mesh, sheet.topology_, sheet.spec_.boundary, sheet.mean_edge_length_);
  if (!boundary.ok()) return boundary.status();

  sheet.lumped_mass_ = Eigen::VectorXd::Zero(sheet.dof_count());
  const std::shared_ptr<const SheetElements> elements = build_sheet_elements(
      mesh, sheet.topology_, mc, *boundary, sheet.spec_.bending, sheet.lumped_mass_);
  sheet.elements_ = elements;

  // Rest strains of the reference configuration: nothing may assume a flat sheet.
  const Eigen::VectorXd& X = sheet.reference_positions_;
  if (sheet.spec_.bending == BendingModel::kHinge) {
    sheet.reference_rest_strains_ = sheet.hinge_angles(X);
  } else {
    sheet.reference_rest_strains_ = shape_operator_strains(*elements, X);
  }

  sheet.force_scale_ = bending_modulus / sheet.mean_edge_length_;
  sheet.membrane_force_scale_ = mc.thickness *
                                std::max(mc.plane_stress(0, 0), mc.plane_stress(1, 1)) *
                                sheet.mean_edge_length_;
  MODALFOLD_RETURN_IF_ERROR(check_thin_sheet(mc, mesh));
  MODALFOLD_RETURN_IF_ERROR(check_representable_scales(
      sheet.membrane_force_scale_ / sheet.mean_edge_length_, sheet.force_scale_,
      sheet.lumped_mass_.sum() /
          static_cast<double>(std::max<Eigen::Index>(1, sheet.lumped_mass_.size()))));

  sheet.mode_dofs_ = DofMap::identified(boundary->representative, boundary->fixed_dofs);
  sheet.fixed_dofs_ = boundary->fixed_dofs;
  const std::vector<int> rigid =
      sheet.spec_.boundary.empty()
          ? rigid_elimination_dofs(mesh)
          : constrained_rigid_elimination_dofs(sheet, boundary->representative);
  sheet.rigid_dofs_eliminated_ = static_cast<int>(rigid.size());
  sheet.fixed_dofs_.insert(sheet.fixed_dofs_.end(), rigid.begin(), rigid.end());
  std::sort(sheet.fixed_dofs_.begin(), sheet.fixed_dofs_.end());
  // With a free lattice the same DOFs remove translation: the lattice gauge leaves no rotation.
  sheet.solver_dofs_ =
      boundary->free_lattice
          ? DofMap::with_free_lattice(boundary->representative, boundary->lattice_offset,
                                      sheet.fixed_dofs_, *boundary->free_lattice)
          : DofMap::identified(boundary->representative, sheet.fixed_dofs_);
  return sheet;
}

std::optional<LatticeVectors> Sheet::lattice_vectors(const Eigen::VectorXd& x) const {
  if (!spec_.boundary.periodic) return std::nullopt;
  if (elements_->free_lattice) return elements_->free_lattice->read(x);
  return LatticeVectors{spec_.boundary.periodic->lattice_vector_0,
                        spec_.boundary.periodic->lattice_vector_1};
}

EnergySplit Sheet::energy(const Eigen::VectorXd& x, const Eigen::VectorXd& rest_strains) const {
  EnergySplit split;
  const SheetElements& e = *elements_;
  for (const auto& m : e.membrane) {
    split.membrane +=
        membrane_energy(gather_positions<3>(e, x, m.vertices), m.rest, e.membrane_stiffness);
  }
  if (spec_.bending == BendingModel::kHinge) {
    for (size_t h = 0; h < e.hinges.size(); ++h) {
      split.bending += hinge_energy(gather_positions<4>(e, x, e.hinges[h].vertices),
                                    e.hinges[h].weight, rest_strains[h]);
    }
  } else {
    for (size_t f = 0; f < e.shape_operators.size(); ++f) {
      const auto& s = e.shape_operators[f];
      split.bending += shape_operator_energy(gather_positions<6>(e, x, s.vertices), s.rest,
                                             e.bending_stiffness, rest_strains.segment<3>(3 * f));
    }
  }
  return split;
}

Eigen::VectorXd Sheet::hinge_angles(const Eigen::VectorXd& x) const {
  const auto& hinges = elements_->hinges;
  Eigen::VectorXd angles(hinges.size());
  for (size_t h = 0; h < hinges.size(); ++h)
    angles[h] = dihedral_angle(gather_positions<4>(*elements_, x, hinges[h].vertices));
  return angles;
}

Eigen::VectorXd Sheet::face_in_plane_strain(const Eigen::VectorXd& x) const {
  const auto& membrane = elements_->membrane;
  Eigen::VectorXd strain(membrane.size());
  for (size_t f = 0; f < membrane.size(); ++f) {
    const Eigen::Matrix2d E = membrane_green_strain(
        gather_positions<3>(*elements_, x, membrane[f].vertices), membrane[f].rest);
    // Principal values of a symmetric 2×2: mean ± radius.
    const double mean = 0.5 * (E(0, 0) + E(1, 1));
    const double radius = std::hypot(0.5 * (E(0, 0) - E(1, 1)), E(0, 1));
    strain[f] = std::abs(mean) + radius;
  }
  return strain;
}

}  // namespace modalfold
