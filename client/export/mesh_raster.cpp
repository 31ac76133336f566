#include "client/export/mesh_raster.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace modalfold {
namespace {

constexpr double kPixelCentre = 0.5;
constexpr double kMaxChannelValue = 255.0;

double edge_function(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double x, double y) {
  return (b.x() - a.x()) * (y - a.y()) - (b.y() - a.y()) * (x - a.x());
}

size_t depth_index(const DepthBuffer& depth, int x, int y) {
  return static_cast<size_t>(y) * static_cast<size_t>(depth.width) + static_cast<size_t>(x);
}

Rgb to_rgb(const Eigen::Vector3d& colour) {
  const Eigen::Vector3d c = colour.cwiseMax(0.0).cwiseMin(kMaxChannelValue);
  return {static_cast<uint8_t>(std::lround(c.x())), static_cast<uint8_t>(std::lround(c.y())),
          static_cast<uint8_t>(std::lround(c.z()))};
}

}  // namespace

DepthBuffer make_depth_buffer(const Image& image) {
  DepthBuffer depth;
  depth.width = image.width;
  depth.height = image.height;
  depth.depth.assign(static_cast<size_t>(image.width) * static_cast<size_t>(image.height),
                     std::numeric_limits<double>::infinity());
  return depth;
}

void fill_triangle(Image& image, DepthBuffer& depth, const std::array<ScreenVertex, 3>& v) {
  const Eigen::Vector3d& p0 = v[0].position;
  const Eigen::Vector3d& p1 = v[1].position;
  const Eigen::Vector3d& p2 = v[2].position;
  const double area = edge_function(p0, p1, p2.x(), p2.y());
  if (area == 0.0 || !std::isfinite(area)) return;
  const double min_x = std::min({p0.x(), p1.x(), p2.x()});
  const double max_x = std::max({p0.x(), p1.x(), p2.x()});
  const double min_y = std::min({p0.y(), p1.y(), p2.y()});
  const double max_y = std::max({p0.y(), p1.y(), p2.y()});
  const int x0 = std::max(0, static_cast<int>(std::floor(min_x)));
  const int x1 = std::min(image.width - 1, static_cast<int>(std::ceil(max_x)));
  const int y0 = std::max(0, static_cast<int>(std::floor(min_y)));
  const int y1 = std::min(image.height - 1, static_cast<int>(std::ceil(max_y)));
  for (int y = y0; y <= y1; ++y) {
    const double sy = y + kPixelCentre;
    for (int x = x0; x <= x1; ++x) {
      const double sx = x + kPixelCentre;
      const double w0 = edge_function(p1, p2, sx, sy) / area;
      const double w1 = edge_function(p2, p0, sx, sy) / area;
      const double w2 = 1.0 - w0 - w1;
      if (w0 < 0.0 || w1 < 0.0 || w2 < 0.0) continue;
      const double z = w0 * p0.z() + w1 * p1.z() + w2 * p2.z();
      double& stored = depth.depth[depth_index(depth, x, y)];
      if (!(z < stored)) continue;
      stored = z;
      set_pixel(image, x, y, to_rgb(w0 * v[0].colour + w1 * v[1].colour + w2 * v[2].colour));
    }
  }
}

void draw_depth_tested_line(Image& image, const DepthBuffer& depth, const Eigen::Vector3d& from,
                            const Eigen::Vector3d& to, Rgb colour, double depth_bias) {
  const Eigen::Vector3d d = to - from;
  const double span = std::max(std::abs(d.x()), std::abs(d.y()));
  if (!std::isfinite(span)) return;
  const int steps = std::max(1, static_cast<int>(std::ceil(span)));
  for (int i = 0; i <= steps; ++i) {
    const Eigen::Vector3d p = from + (static_cast<double>(i) / steps) * d;
    const int x = static_cast<int>(std::floor(p.x()));
    const int y = static_cast<int>(std::floor(p.y()));
    if (!contains(image, x, y)) continue;
    if (p.z() - depth_bias <= depth.depth[depth_index(depth, x, y)]) set_pixel(image, x, y, colour);
  }
}

}  // namespace modalfold
