#include "core/mesh/nested_grid.h"

#include <algorithm>
#include <cmath>

namespace modalfold {
namespace {

/// Coordinates closer than this fraction of the sheet's size are on one grid line: far below
/// any cell of a mesh one would solve (a million cells across are 1e-6 of the size), far
/// above the round-off of generated coordinates.
constexpr double kGridTolerance = 1e-9;

/// A grid cell's corner, relative to its lower-left corner: (di, dj) in {0, 1}².
struct LocalCorner {
  int di = 0;
  int dj = 0;
};
using LocalTriangle = std::array<LocalCorner, 3>;

/// The grid lines of one coordinate: its distinct values, evenly spaced, or none.
std::optional<int> even_lines(const Eigen::VectorXd& values, double tolerance, double& low,
                              double& spacing) {
  std::vector<double> sorted(values.data(), values.data() + values.size());
  std::sort(sorted.begin(), sorted.end());
  std::vector<double> lines{sorted.front()};
  for (double v : sorted) {
    if (v - lines.back() > tolerance) lines.push_back(v);
  }
  const int cells = static_cast<int>(lines.size()) - 1;
  if (cells < 2 || cells % 2 != 0) return std::nullopt;
  low = lines.front();
  spacing = (lines.back() - lines.front()) / cells;
  for (int k = 0; k <= cells; ++k) {
    if (std::abs(lines[k] - (low + k * spacing)) > tolerance) return std::nullopt;
  }
  return cells;
}

/// Barycentric weights of (s, t) in a local triangle (coordinates in cell units).
std::array<double, 3> barycentric(const std::array<Eigen::Vector2d, 3>& corner, double s,
                                  double t) {
  const Eigen::Vector2d e1 = corner[1] - corner[0];
  const Eigen::Vector2d e2 = corner[2] - corner[0];
  const Eigen::Vector2d p = Eigen::Vector2d(s, t) - corner[0];
  const double det = e1.x() * e2.y() - e1.y() * e2.x();
  const double w1 = (p.x() * e2.y() - p.y() * e2.x()) / det;
  const double w2 = (e1.x() * p.y() - e1.y() * p.x()) / det;
  return {1.0 - w1 - w2, w1, w2};
}

/// The grid's shape: cells across, each vertex's grid point and each cell's two faces.
class GridShape {
 public:
  bool read(const TriangleMesh& mesh) {
    const double size = mesh.bounding_box_diagonal();
    const double tolerance = kGridTolerance * size;
    if (mesh.vertex_count() == 0 || size <= 0.0) return false;
    const auto z = mesh.vertices.col(2);
    if (z.maxCoeff() - z.minCoeff() > tolerance) return false;
    double x0 = 0.0, hx = 0.0, y0 = 0.0, hy = 0.0;
    const auto cx = even_lines(mesh.vertices.col(0), tolerance, x0, hx);
    const auto cy = even_lines(mesh.vertices.col(1), tolerance, y0, hy);
    if (!cx || !cy) return false;
    nx_ = *cx;
    ny_ = *cy;
    if (mesh.vertex_count() != (nx_ + 1) * (ny_ + 1) || mesh.face_count() != 2 * nx_ * ny_) {
      return false;
    }
    point_.resize(mesh.vertex_count());
    at_.assign(mesh.vertex_count(), -1);
    for (int v = 0; v < mesh.vertex_count(); ++v) {
      const double fi = (mesh.vertices(v, 0) - x0) / hx;
      const double fj = (mesh.vertices(v, 1) - y0) / hy;
      const int i = static_cast<int>(std::lround(fi));
      const int j = static_cast<int>(std::lround(fj));
      if (std::abs(fi - i) * hx > tolerance || std::abs(fj - j) * hy > tolerance) return false;
      int& slot = at_[j * (nx_ + 1) + i];
      if (slot >= 0) return false;
      slot = v;
      point_[v] = {i, j};
    }
    return read_faces(mesh);
  }

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  int vertex_at(int i, int j) const { return at_[j * (nx_ + 1) + i]; }
  const std::array<int, 2>& point(int v) const { return point_[v]; }
  /// The two faces of cell (i, j) in local corners, in the mesh's winding.
  const std::array<LocalTriangle, 2>& cell_faces(int i, int j) const {
    return cell_faces_[j * nx_ + i];
  }

 private:
  /// Every face within one cell, two a cell, every cell split by the same diagonal.
  bool read_faces(const TriangleMesh& mesh) {
    cell_faces_.assign(static_cast<std::size_t>(nx_) * ny_, {});
    std::vector<int> filled(cell_faces_.size(), 0);
    int diagonal = -1;  // 0: the falling one (omits (0,0) or (1,1)), 1: the rising one
    for (int f = 0; f < mesh.face_count(); ++f) {
      int ci = nx_, cj = ny_;
      for (int k = 0; k < 3; ++k) {
        ci = std::min(ci, point_[mesh.faces(f, k)][0]);
        cj = std::min(cj, point_[mesh.faces(f, k)][1]);
      }
      if (ci >= nx_ || cj >= ny_) return false;
      LocalTriangle local;
      int present = 0;  // bit di + 2 dj of each corner
      for (int k = 0; k < 3; ++k) {
        const auto& p = point_[mesh.faces(f, k)];
        local[k] = {p[0] - ci, p[1] - cj};
        if (local[k].di > 1 || local[k].dj > 1) return false;
        present |= 1 << (local[k].di + 2 * local[k].dj);
      }
      const int omitted = 0b1111 & ~present;
      if (omitted != 0b0001 && omitted != 0b1000 && omitted != 0b0010 && omitted != 0b0100) {
        return false;  // a repeated corner
      }
      const int this_diagonal = omitted == 0b0001 || omitted == 0b1000 ? 0 : 1;
      if (diagonal >= 0 && this_diagonal != diagonal) return false;
      diagonal = this_diagonal;
      const std::size_t cell = static_cast<std::size_t>(cj) * nx_ + ci;
      // Slot 0 holds the face that omits the lower of the diagonal's two corners: a cell's
      // two faces then take both slots, once each.
      const int slot = omitted == 0b0001 || omitted == 0b0010 ? 0 : 1;
      if (filled[cell] & (1 << slot)) return false;
      filled[cell] |= 1 << slot;
      cell_faces_[cell][slot] = local;
    }
    return true;
  }

  int nx_ = 0;
  int ny_ = 0;
  std::vector<std::array<int, 2>> point_;
  std::vector<int> at_;
  std::vector<std::array<LocalTriangle, 2>> cell_faces_;
};

}  // namespace

std::optional<NestedGrid> coarsen_grid(const TriangleMesh& fine) {
  GridShape shape;
  if (!shape.read(fine)) return std::nullopt;
  NestedGrid grid;
  grid.cells_x = shape.nx() / 2;
  grid.cells_y = shape.ny() / 2;
  const int row = grid.cells_x + 1;
  const auto coarse_vertex = [row](int i, int j) { return j * row + i; };
  grid.coarse.vertices.resize(static_cast<Eigen::Index>(row) * (grid.cells_y + 1), 3);
  grid.fine_vertex.resize(grid.coarse.vertices.rows());
  for (int j = 0; j <= grid.cells_y; ++j) {
    for (int i = 0; i <= grid.cells_x; ++i) {
      const int v = shape.vertex_at(2 * i, 2 * j);
      grid.fine_vertex[coarse_vertex(i, j)] = v;
      grid.coarse.vertices.row(coarse_vertex(i, j)) = fine.vertices.row(v);
    }
  }
  // Each coarse cell is split as the fine cell at its lower-left corner, in its winding.
  grid.coarse.faces.resize(2 * grid.cells_x * grid.cells_y, 3);
  int face = 0;
  for (int j = 0; j < grid.cells_y; ++j) {
    for (int i = 0; i < grid.cells_x; ++i) {
      for (const LocalTriangle& local : shape.cell_faces(2 * i, 2 * j)) {
        for (int k = 0; k < 3; ++k) {
          grid.coarse.faces(face, k) = coarse_vertex(i + local[k].di, j + local[k].dj);
        }
        ++face;
      }
    }
  }
  grid.corners.resize(fine.vertex_count());
  grid.weights.resize(fine.vertex_count());
  for (int v = 0; v < fine.vertex_count(); ++v) {
    const auto [fi, fj] = shape.point(v);
    const int i = std::min(fi / 2, grid.cells_x - 1);
    const int j = std::min(fj / 2, grid.cells_y - 1);
    const double s = 0.5 * (fi - 2 * i);
    const double t = 0.5 * (fj - 2 * j);
    for (const LocalTriangle& local : shape.cell_faces(2 * i, 2 * j)) {
      std::array<Eigen::Vector2d, 3> corner;
      for (int k = 0; k < 3; ++k) corner[k] = Eigen::Vector2d(local[k].di, local[k].dj);
      const std::array<double, 3> w = barycentric(corner, s, t);
      if (*std::min_element(w.begin(), w.end()) < -kGridTolerance) continue;
      for (int k = 0; k < 3; ++k) {
        grid.corners[v][k] = coarse_vertex(i + local[k].di, j + local[k].dj);
        grid.weights[v][k] = w[k];
      }
      break;
    }
  }
  return grid;
}

Eigen::VectorXd prolong(const NestedGrid& grid, const Eigen::VectorXd& coarse) {
  Eigen::VectorXd fine(3 * static_cast<Eigen::Index>(grid.corners.size()));
  for (std::size_t v = 0; v < grid.corners.size(); ++v) {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) p += grid.weights[v][k] * coarse.segment<3>(3 * grid.corners[v][k]);
    fine.segment<3>(3 * static_cast<Eigen::Index>(v)) = p;
  }
  return fine;
}

Eigen::VectorXd restrict_to_coarse(const NestedGrid& grid, const Eigen::VectorXd& fine) {
  Eigen::VectorXd coarse(3 * static_cast<Eigen::Index>(grid.fine_vertex.size()));
  for (std::size_t v = 0; v < grid.fine_vertex.size(); ++v) {
    coarse.segment<3>(3 * static_cast<Eigen::Index>(v)) = fine.segment<3>(3 * grid.fine_vertex[v]);
  }
  return coarse;
}

}  // namespace modalfold
