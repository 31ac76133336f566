#include "bench/tradeoff/plate_theory.h"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/mesh/mesh_topology.h"

namespace modalfold::bench {
namespace {

constexpr int kZ = 2;  ///< out-of-plane axis
/// Analytic eigenvalues closer than this (relative) are one degenerate group: they are
/// equal in exact arithmetic ((m, n) and (n, m) on a square), so only round-off separates them.
constexpr double kAnalyticTieGap = 1e-12;
/// A vertex is on the clamped edge within this fraction of the mesh's size (grid round-off).
constexpr double kOnEdgeTolerance = 1e-9;

double mac_with_span(const Eigen::VectorXd& u, const Eigen::MatrixXd& span) {
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(span);
  const Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(span.rows(), span.cols());
  return (q.transpose() * u).squaredNorm() / u.squaredNorm();
}

}  // namespace

std::vector<PlateMode> simply_supported_plate_modes(double a, double b,
                                                    const IsotropicMaterial& material, int count) {
  const double h = material.thickness;
  const double nu = material.poisson_ratio;
  const double flexural_rigidity = material.youngs_modulus * h * h * h / (12.0 * (1.0 - nu * nu));
  const double pi4 = std::pow(std::numbers::pi, 4);
  // Every one of the `count` smallest has m, n <= count (λ grows with both).
  std::vector<PlateMode> modes;
  for (int m = 1; m <= count; ++m) {
    for (int n = 1; n <= count; ++n) {
      const double k2 = m * m / (a * a) + n * n / (b * b);
      modes.push_back({m, n, flexural_rigidity * pi4 * k2 * k2 / (material.density * h)});
    }
  }
  std::stable_sort(modes.begin(), modes.end(), [](const PlateMode& p, const PlateMode& q) {
    return p.eigenvalue < q.eigenvalue;
  });
  modes.resize(static_cast<size_t>(std::max(count, 0)));
  return modes;
}

BoundaryConditions simple_support(const TriangleMesh& mesh) {
  const MeshTopology topology = build_topology(mesh);
  BoundaryConditions boundary;
  for (const std::vector<int>& loop : topology.boundary_loops) {
    for (int v : loop) {
      VertexPin pin;
      pin.vertex = v;
      boundary.pins.push_back(pin);
    }
  }
  return boundary;
}

std::vector<double> square_cantilever_frequency_parameters() {
  return {3.492, 8.525, 21.43, 27.33, 31.11};
}

double frequency_parameter(double eigenvalue, double side, const IsotropicMaterial& material) {
  const double h = material.thickness;
  const double nu = material.poisson_ratio;
  const double flexural_rigidity = material.youngs_modulus * h * h * h / (12.0 * (1.0 - nu * nu));
  return std::sqrt(eigenvalue) * side * side * std::sqrt(material.density * h / flexural_rigidity);
}

BoundaryConditions clamped_left_edge(const TriangleMesh& mesh) {
  const double left = mesh.vertices.col(0).minCoeff();
  const double tolerance = kOnEdgeTolerance * mesh.bounding_box_diagonal();
  ClampedEdge clamp;
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    if (mesh.vertices(v, 0) <= left + tolerance) clamp.vertices.push_back(v);
  }
  BoundaryConditions boundary;
  boundary.clamped_edges.push_back(clamp);
  return boundary;
}

Eigen::VectorXd plate_mode_shape(const TriangleMesh& mesh, const PlateMode& mode) {
  const Eigen::Vector3d lo = mesh.vertices.colwise().minCoeff();
  const Eigen::Vector3d hi = mesh.vertices.colwise().maxCoeff();
  const double a = hi.x() - lo.x();
  const double b = hi.y() - lo.y();
  Eigen::VectorXd w = Eigen::VectorXd::Zero(3 * mesh.vertex_count());
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    w[3 * v + kZ] = std::sin(mode.m * std::numbers::pi * (mesh.vertices(v, 0) - lo.x()) / a) *
                    std::sin(mode.n * std::numbers::pi * (mesh.vertices(v, 1) - lo.y()) / b);
  }
  return w.normalized();
}

std::vector<std::vector<int>> plate_degenerate_groups(const std::vector<PlateMode>& plate) {
  std::vector<std::vector<int>> groups;
  for (size_t k = 0; k < plate.size(); ++k) {
    const bool joins = k > 0 && plate[k].eigenvalue - plate[k - 1].eigenvalue <=
                                    kAnalyticTieGap * plate[k].eigenvalue;
    if (!joins) groups.emplace_back();
    groups.back().push_back(static_cast<int>(k));
  }
  return groups;
}

PlateComparison compare_with_plate(const TriangleMesh& mesh, const Eigen::VectorXd& eigenvalues,
                                   const Eigen::MatrixXd& vectors, int rigid_count,
                                   const std::vector<PlateMode>& plate) {
  const auto count = static_cast<Eigen::Index>(plate.size());
  PlateComparison out;
  out.relative_error.resize(count);
  out.subspace_mac.resize(count);
  for (const std::vector<int>& group : plate_degenerate_groups(plate)) {
    Eigen::MatrixXd span(vectors.rows(), static_cast<Eigen::Index>(group.size()));
    for (size_t g = 0; g < group.size(); ++g) {
      span.col(static_cast<Eigen::Index>(g)) =
          plate_mode_shape(mesh, plate[static_cast<size_t>(group[g])]);
    }
    double lowest = eigenvalues[rigid_count + group.front()];
    double highest = lowest;
    double sum = 0.0;
    for (int k : group) {
      const double lambda = eigenvalues[rigid_count + k];
      out.relative_error[k] = (lambda - plate[static_cast<size_t>(k)].eigenvalue) /
                              plate[static_cast<size_t>(k)].eigenvalue;
      out.subspace_mac[k] = mac_with_span(vectors.col(rigid_count + k), span);
      lowest = std::min(lowest, lambda);
      highest = std::max(highest, lambda);
      sum += lambda;
    }
    if (group.size() > 1)
      out.pair_splitting.push_back((highest - lowest) / (sum / static_cast<double>(group.size())));
  }
  return out;
}

double PlateComparison::max_abs_error() const { return relative_error.cwiseAbs().maxCoeff(); }
double PlateComparison::min_mac() const { return subspace_mac.minCoeff(); }
double PlateComparison::max_splitting() const {
  return pair_splitting.empty() ? 0.0
                                : *std::max_element(pair_splitting.begin(), pair_splitting.end());
}

}  // namespace modalfold::bench
