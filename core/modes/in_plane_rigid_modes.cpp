#include "core/modes/in_plane_rigid_modes.h"

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <algorithm>
#include <limits>
#include <vector>

#include "core/model/sheet.h"
#include "core/solve/sparse_cholesky.h"

namespace modalfold {
namespace {

/// Columns of rigid_basis that move the sheet in its plane: x and y translation, rotation
/// about z.
constexpr int kInPlaneRigidColumns[] = {0, 1, 5};
constexpr int kInPlaneRigidCount = 3;
constexpr int kInPlaneAxes = 2;

/// True when no constraint touches an in-plane rigid motion of the sheet's faces.
bool in_plane_motion_is_free(const Sheet& sheet) {
  const DofMap& dofs = sheet.mode_dofs();
  if (sheet.topology().component_count != 1 || dofs.has_identified_dofs() || dofs.is_weighted())
    return false;
  const std::vector<char> used = vertices_used_by(sheet.mesh().faces, sheet.vertex_count());
  for (int v = 0; v < sheet.vertex_count(); ++v) {
    if (!used[static_cast<size_t>(v)]) continue;
    for (int axis = 0; axis < kInPlaneAxes; ++axis) {
      if (dofs.reduced_index(3 * v + axis) < 0) return false;
    }
  }
  return true;
}

/// Points where the rigid modes are penalised (farthest-point samples over the sheet): a
/// rigid-like motion can dodge the penalty only by a local dent at every point, each costing
/// membrane energy, so the more points the closer the bound comes to the first flexible
/// eigenvalue (a single pinned point gives a bound 30 times too low on the 0.2 m square).
/// The penalty's clique of 2 x 128 DOFs adds about 3% to the factor at 160x160.
constexpr int kPenaltyPoints = 128;
/// Penalty stiffness over the block's trial quotient (an upper bound of its first flexible
/// eigenvalue): the penalised rigid directions sit well above that eigenvalue and do not set
/// the bound. Any value >= 0 keeps the proof valid; this one keeps K + W as well conditioned
/// as K (the membrane's largest eigenvalue is orders above the trial quotient).
constexpr double kPenaltyOverTrial = 10.0;

/// Up to `count` vertices some face uses, spread by farthest-point sampling from the one
/// nearest the centroid (first index on ties, so deterministic).
std::vector<int> spread_vertices(const Sheet& sheet, int count) {
  const Eigen::VectorXd& X = sheet.reference_positions();
  const int n = sheet.vertex_count();
  const std::vector<char> used = vertices_used_by(sheet.mesh().faces, n);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  int used_count = 0;
  for (int v = 0; v < n; ++v) {
    if (!used[static_cast<size_t>(v)]) continue;
    centroid += X.segment<3>(3 * v);
    ++used_count;
  }
  centroid /= std::max(used_count, 1);
  constexpr double kTaken = -1.0;
  std::vector<double> distance(static_cast<size_t>(n), kTaken);
  int next = -1;
  double nearest = std::numeric_limits<double>::infinity();
  for (int v = 0; v < n; ++v) {
    if (!used[static_cast<size_t>(v)]) continue;
    distance[static_cast<size_t>(v)] = std::numeric_limits<double>::infinity();
    const double d = (X.segment<3>(3 * v) - centroid).squaredNorm();
    if (d < nearest) nearest = d, next = v;
  }
  std::vector<int> points;
  while (next >= 0 && static_cast<int>(points.size()) < count) {
    points.push_back(next);
    distance[static_cast<size_t>(next)] = kTaken;
    const Eigen::Vector3d p = X.segment<3>(3 * next);
    next = -1;
    double farthest = kTaken;
    for (int v = 0; v < n; ++v) {
      double& d = distance[static_cast<size_t>(v)];
      if (d == kTaken) continue;
      d = std::min(d, (X.segment<3>(3 * v) - p).squaredNorm());
      if (d > farthest) farthest = d, next = v;
    }
  }
  return points;
}

/// The block's DOFs eliminated vertex by vertex in `vertex_order`, x before y, the penalised
/// ones last (their clique then fills nothing); empty when the order misses a DOF.
std::vector<int> in_plane_order(const DofMap& dofs, const std::vector<int>& local,
                                const std::vector<int>& penalised,
                                const std::vector<int>& vertex_order) {
  const int m =
      static_cast<int>(std::count_if(local.begin(), local.end(), [](int k) { return k >= 0; }));
  std::vector<char> last(static_cast<size_t>(m), 0);
  for (int k : penalised) last[static_cast<size_t>(k)] = 1;
  std::vector<int> order;
  order.reserve(static_cast<size_t>(m));
  for (int v : vertex_order) {
    for (int axis = 0; axis < kInPlaneAxes; ++axis) {
      const int r = dofs.reduced_index(3 * v + axis);
      const int k = r < 0 ? -1 : local[static_cast<size_t>(r)];
      if (k >= 0 && !last[static_cast<size_t>(k)]) order.push_back(k);
    }
  }
  if (static_cast<int>(order.size() + penalised.size()) != m) return {};
  order.insert(order.end(), penalised.begin(), penalised.end());
  return order;
}

/// K − σM + W in one pass over K's columns: each penalised column's clique entries merged
/// into K's (both sorted by row; a shared entry is (k − σm) + w, the order a triplet
/// assembly sums them in), where triplets and their sort held about three copies of K.
/// `G`: the penalty's rows over the penalised DOFs (W = penalty G Gᵀ there).
SparseUpper penalised_shifted_stiffness(const ModeBlock& block, const std::vector<int>& penalised,
                                        const Eigen::MatrixXd& G, double sigma, double penalty) {
  const SparseUpper& K = block.stiffness;
  const Eigen::Index n = K.cols();
  std::vector<int> slot(static_cast<size_t>(n), -1);  // column's position among the penalised
  for (size_t i = 0; i < penalised.size(); ++i)
    slot[static_cast<size_t>(penalised[i])] = static_cast<int>(i);
  SparseUpper shifted(n, n);
  std::vector<int> outer(static_cast<size_t>(n) + 1, 0);
  std::vector<int> inner;
  std::vector<double> values;
  const size_t clique = penalised.size() * (penalised.size() + 1) / 2;
  inner.reserve(static_cast<size_t>(K.nonZeros()) + clique);
  values.reserve(inner.capacity());
  for (Eigen::Index c = 0; c < n; ++c) {
    const int j = slot[static_cast<size_t>(c)];
    size_t next = 0;  // the next penalised row of this column's clique entries
    auto add_clique_rows_below = [&](Eigen::Index row) {
      for (; j >= 0 && next <= static_cast<size_t>(j) && penalised[next] < row; ++next) {
        inner.push_back(penalised[next]);
        values.push_back(penalty * G.row(static_cast<Eigen::Index>(next)).dot(G.row(j)));
      }
    };
    for (SparseUpper::InnerIterator it(K, c); it; ++it) {
      add_clique_rows_below(it.row());
      double value = it.value() - (it.row() == c ? sigma * block.mass[c] : 0.0);
      if (j >= 0 && next <= static_cast<size_t>(j) && penalised[next] == it.row()) {
        value += penalty * G.row(static_cast<Eigen::Index>(next)).dot(G.row(j));
        ++next;
      }
      inner.push_back(static_cast<int>(it.row()));
      values.push_back(value);
    }
    add_clique_rows_below(c + 1);
    outer[static_cast<size_t>(c) + 1] = static_cast<int>(inner.size());
  }
  shifted.resizeNonZeros(static_cast<Eigen::Index>(inner.size()));
  std::copy(outer.begin(), outer.end(), shifted.outerIndexPtr());
  std::copy(inner.begin(), inner.end(), shifted.innerIndexPtr());
  std::copy(values.begin(), values.end(), shifted.valuePtr());
  return shifted;
}

}  // namespace

Eigen::MatrixXd rigid_basis(const Sheet& sheet, const DofMap& dofs) {
  const Eigen::VectorXd& X = sheet.reference_positions();
  const int n = sheet.vertex_count();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int v = 0; v < n; ++v) centroid += X.segment<3>(3 * v);
  centroid /= n;
  Eigen::MatrixXd full = Eigen::MatrixXd::Zero(3 * n, 6);
  for (int v = 0; v < n; ++v) {
    const Eigen::Vector3d p = X.segment<3>(3 * v) - centroid;
    for (int k = 0; k < 3; ++k) {
      full(3 * v + k, k) = 1.0;
      Eigen::Vector3d omega = Eigen::Vector3d::Zero();
      omega[k] = 1.0;
      full.block<3, 1>(3 * v, 3 + k) = omega.cross(p);
    }
  }
  Eigen::MatrixXd reduced(dofs.free_count(), 6);
  for (int k = 0; k < 6; ++k) reduced.col(k) = dofs.restrict_vector(full.col(k));
  return reduced;
}

std::optional<BlockModes> in_plane_rigid_modes(const Sheet& sheet, const ModeBlock& block) {
  if (!in_plane_motion_is_free(sheet)) return std::nullopt;
  const Eigen::MatrixXd all = rigid_basis(sheet, sheet.mode_dofs());
  const Eigen::Index m = static_cast<Eigen::Index>(block.rows.size());
  Eigen::MatrixXd rigid(m, kInPlaneRigidCount);
  for (int k = 0; k < kInPlaneRigidCount; ++k) {
    for (Eigen::Index i = 0; i < m; ++i)
      rigid(i, k) = all(block.rows[static_cast<size_t>(i)], kInPlaneRigidColumns[k]);
  }
  // M-orthonormal: with G = RᵀMR = LLᵀ, (R L⁻ᵀ)ᵀ M (R L⁻ᵀ) = I.
  const Eigen::MatrixXd gram = rigid.transpose() * block.mass.asDiagonal() * rigid;
  const Eigen::LLT<Eigen::MatrixXd> factor(gram);
  if (factor.info() != Eigen::Success) return std::nullopt;
  rigid = factor.matrixL().solve(rigid.transpose()).transpose();
  // Rayleigh-Ritz in their span: the values are what K does to them, round-off only.
  const Eigen::MatrixXd projected =
      rigid.transpose() * (block.stiffness.selfadjointView<Eigen::Upper>() * rigid);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ritz(projected);
  if (ritz.info() != Eigen::Success) return std::nullopt;
  BlockModes modes;
  modes.values = ritz.eigenvalues();  // ascending
  modes.vectors = rigid * ritz.eigenvectors();
  return modes;
}

bool flexible_modes_lie_above(const Sheet& sheet, const ModeBlock& block,
                              const Eigen::MatrixXd& rigid, double sigma, int threads,
                              const std::vector<int>& vertex_order) {
  const DofMap& dofs = sheet.mode_dofs();
  std::vector<int> local(static_cast<size_t>(dofs.free_count()), -1);
  for (size_t k = 0; k < block.rows.size(); ++k) local[block.rows[k]] = static_cast<int>(k);
  std::vector<int> penalised;
  for (int v : spread_vertices(sheet, kPenaltyPoints)) {
    for (int axis = 0; axis < kInPlaneAxes; ++axis) {
      const int r = dofs.reduced_index(3 * v + axis);
      if (r < 0 || local[static_cast<size_t>(r)] < 0) return false;
      penalised.push_back(local[static_cast<size_t>(r)]);
    }
  }
  std::sort(penalised.begin(), penalised.end());
  // W = c G Gᵀ with G = M R H⁻¹ on the penalised DOFs, H = Rᵀ M R there: positive
  // semidefinite of rank 3, and c on the rigid modes (Rᵀ W R = c I), however few the points.
  const Eigen::Index m = static_cast<Eigen::Index>(penalised.size());
  Eigen::MatrixXd G(m, rigid.cols());
  for (Eigen::Index i = 0; i < m; ++i) {
    const int k = penalised[static_cast<size_t>(i)];
    G.row(i) = block.mass[k] * rigid.row(k);
  }
  Eigen::MatrixXd points_gram = Eigen::MatrixXd::Zero(rigid.cols(), rigid.cols());
  for (Eigen::Index i = 0; i < m; ++i)
    points_gram += rigid.row(penalised[static_cast<size_t>(i)]).transpose() * G.row(i);
  const Eigen::LLT<Eigen::MatrixXd> gram(points_gram);
  if (gram.info() != Eigen::Success) return false;  // the points do not hold every rigid mode
  G = gram.solve(G.transpose()).transpose();
  const SparseUpper shifted =
      penalised_shifted_stiffness(block, penalised, G, sigma, kPenaltyOverTrial * block.trial);
  SparseCholesky cholesky(CholeskyMethod::kAuto, threads, CholeskyOrdering::kNestedDissection);
  const std::vector<int> order = in_plane_order(dofs, local, penalised, vertex_order);
  if (order.empty()) {
    cholesky.analyze(shifted);
  } else {
    cholesky.analyze(shifted, order);
  }
  return cholesky.factorize(shifted, 0.0);
}

}  // namespace modalfold
