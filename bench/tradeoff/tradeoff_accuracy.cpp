#include "bench/tradeoff/tradeoff_accuracy.h"

#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace modalfold::bench {
namespace {

int grid_vertex(int resolution, int i, int j) { return j * (resolution + 1) + i; }

/// RMS vertex distance between y and z (both 3n) after moving y rigidly onto z (Kabsch).
double aligned_rms(const Eigen::VectorXd& y, const Eigen::VectorXd& z) {
  const Eigen::Index n = y.size() / 3;
  const Eigen::Map<const Eigen::Matrix3Xd> Y(y.data(), 3, n);
  const Eigen::Map<const Eigen::Matrix3Xd> Z(z.data(), 3, n);
  const Eigen::Vector3d cy = Y.rowwise().mean();
  const Eigen::Vector3d cz = Z.rowwise().mean();
  const Eigen::Matrix3Xd Yc = Y.colwise() - cy;
  const Eigen::Matrix3Xd Zc = Z.colwise() - cz;
  const Eigen::Matrix3d H = Yc * Zc.transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  const Eigen::Matrix3d R = svd.matrixV() * d * svd.matrixU().transpose();
  return std::sqrt((R * Yc - Zc).squaredNorm() / static_cast<double>(n));
}

double mac(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const double ab = a.dot(b);
  return ab * ab / (a.squaredNorm() * b.squaredNorm());
}

}  // namespace

GridInterpolation::GridInterpolation(int coarse_resolution, int fine_resolution) {
  const int ratio = fine_resolution / coarse_resolution;
  samples_.resize(static_cast<size_t>((fine_resolution + 1) * (fine_resolution + 1)));
  for (int J = 0; J <= fine_resolution; ++J) {
    for (int I = 0; I <= fine_resolution; ++I) {
      // Coarse cell and local coordinates (s, t) in [0, 1]²; the last row/column of vertices
      // belongs to the last cell.
      const int i = std::min(I / ratio, coarse_resolution - 1);
      const int j = std::min(J / ratio, coarse_resolution - 1);
      const double s = static_cast<double>(I - i * ratio) / ratio;
      const double t = static_cast<double>(J - j * ratio) / ratio;
      Sample& sample = samples_[static_cast<size_t>(grid_vertex(fine_resolution, I, J))];
      // The falling diagonal (i+1, j)-(i, j+1) splits the cell (mesh_generators.h, kUniform).
      if (s + t <= 1.0) {
        sample = {{grid_vertex(coarse_resolution, i, j), grid_vertex(coarse_resolution, i + 1, j),
                   grid_vertex(coarse_resolution, i, j + 1)},
                  {1.0 - s - t, s, t}};
      } else {
        sample = {
            {grid_vertex(coarse_resolution, i + 1, j + 1), grid_vertex(coarse_resolution, i + 1, j),
             grid_vertex(coarse_resolution, i, j + 1)},
            {s + t - 1.0, 1.0 - t, 1.0 - s}};
      }
    }
  }
}

Eigen::VectorXd GridInterpolation::to_fine(const Eigen::VectorXd& coarse) const {
  Eigen::VectorXd fine = Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(samples_.size()));
  for (size_t v = 0; v < samples_.size(); ++v) {
    for (int k = 0; k < 3; ++k) {
      fine.segment<3>(3 * static_cast<Eigen::Index>(v)) +=
          samples_[v].weight[k] * coarse.segment<3>(3 * samples_[v].vertex[k]);
    }
  }
  return fine;
}

std::vector<std::vector<int>> degenerate_groups(const Eigen::VectorXd& flexible_eigenvalues) {
  std::vector<std::vector<int>> groups;
  for (Eigen::Index k = 0; k < flexible_eigenvalues.size(); ++k) {
    const bool joins = k > 0 && flexible_eigenvalues[k] - flexible_eigenvalues[k - 1] <=
                                    kDegenerateGap * flexible_eigenvalues[k];
    if (!joins) groups.emplace_back();
    groups.back().push_back(static_cast<int>(k));
  }
  return groups;
}

ModeAccuracy compare_modes(const ModesCase& coarse, int coarse_resolution,
                           const ModesCase& reference, int reference_resolution) {
  const GridInterpolation to_reference(coarse_resolution, reference_resolution);
  const int flexible_ref = static_cast<int>(reference.eigenvalues.size()) - reference.rigid_count;
  const Eigen::VectorXd ref_flexible = reference.eigenvalues.tail(flexible_ref);
  const auto groups = degenerate_groups(ref_flexible);
  ModeAccuracy out;
  out.min_subspace_mac = 1.0;
  out.min_plain_mac = 1.0;
  for (int k = 0; k < kComparedModes; ++k) {
    const int c = coarse.rigid_count + k;
    const int r = reference.rigid_count + k;
    const double error = std::abs(coarse.eigenvalues[c] - reference.eigenvalues[r]) /
                         std::abs(reference.eigenvalues[r]);
    out.max_eigenvalue_error = std::max(out.max_eigenvalue_error, error);
    out.mean_eigenvalue_error += error / kComparedModes;

    const Eigen::VectorXd u = to_reference.to_fine(coarse.vectors.col(c));
    out.min_plain_mac = std::min(out.min_plain_mac, mac(u, reference.vectors.col(r)));
    const auto group = std::find_if(groups.begin(), groups.end(), [&](const std::vector<int>& g) {
      return std::find(g.begin(), g.end(), k) != g.end();
    });
    const std::vector<int> members = group != groups.end() ? *group : std::vector<int>{k};
    Eigen::MatrixXd span(u.size(), static_cast<Eigen::Index>(members.size()));
    for (size_t g = 0; g < members.size(); ++g) {
      span.col(static_cast<Eigen::Index>(g)) =
          reference.vectors.col(reference.rigid_count + members[g]);
    }
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(span);
    const Eigen::MatrixXd q =
        qr.householderQ() * Eigen::MatrixXd::Identity(span.rows(), span.cols());
    const double projected = (q.transpose() * u).squaredNorm() / u.squaredNorm();
    out.min_subspace_mac = std::min(out.min_subspace_mac, projected);
  }
  return out;
}

Eigen::VectorXd relabelled(const Eigen::VectorXd& y, int resolution, int symmetry) {
  Eigen::VectorXd out(y.size());
  for (int J = 0; J <= resolution; ++J) {
    for (int I = 0; I <= resolution; ++I) {
      int a = (symmetry & 1) != 0 ? resolution - I : I;
      int b = (symmetry & 2) != 0 ? resolution - J : J;
      if ((symmetry & 4) != 0) std::swap(a, b);
      out.segment<3>(3 * grid_vertex(resolution, I, J)) =
          y.segment<3>(3 * grid_vertex(resolution, a, b));
    }
  }
  return out;
}

FoldAccuracy compare_folds(const FoldCase& coarse, int coarse_resolution, const FoldCase& reference,
                           int reference_resolution) {
  const GridInterpolation to_reference(coarse_resolution, reference_resolution);
  const Eigen::VectorXd y = to_reference.to_fine(coarse.positions);
  FoldAccuracy out;
  out.shape_distance = std::numeric_limits<double>::infinity();
  for (int symmetry = 0; symmetry < kSquareSymmetries; ++symmetry) {
    Eigen::VectorXd candidate = relabelled(y, reference_resolution, symmetry);
    out.shape_distance = std::min(out.shape_distance, aligned_rms(candidate, reference.positions));
    for (Eigen::Index v = 0; v < candidate.size() / 3; ++v)
      candidate[3 * v + 2] = -candidate[3 * v + 2];
    out.shape_distance = std::min(out.shape_distance, aligned_rms(candidate, reference.positions));
  }
  out.shape_distance /= kSheetSize;
  out.strain_error = std::abs(coarse.max_in_plane_strain - reference.max_in_plane_strain) /
                     reference.max_in_plane_strain;
  return out;
}

}  // namespace modalfold::bench
