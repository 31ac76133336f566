#include "client/export/render_png.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <string>

#include "client/export/bitmap_font.h"
#include "client/export/colour_map.h"
#include "client/export/mesh_raster.h"
#include "client/export/number_format.h"
#include "client/export/ortho_camera.h"
#include "client/export/raster_lines.h"

namespace modalfold {
namespace {

/// Free border around the fitted bounding box, as a fraction of the smaller viewport side.
constexpr double kFitMarginFraction = 0.06;
/// Edges are drawn where they are at most this fraction of the scene's depth extent behind
/// the nearest surface: enough to win against their own faces, too little to show through.
constexpr double kEdgeDepthBiasFraction = 2e-3;
/// Colour bar and label layout, in font pixels (multiplied by RenderOptions::text_scale).
constexpr int kBarWidthFontPx = 8;
/// Digits of the coefficient and strain labels.
constexpr int kLabelSignificantDigits = 3;
constexpr Rgb kTextColour{30, 30, 30};
constexpr Rgb kTileSeparatorColour{215, 215, 215};
constexpr char kColourBarTitle[] = "strain";
/// The colour bar panel is at least as wide as this label, the longest a 3-digit number
/// usually formats to, so filmstrips of different sequences line up.
constexpr char kWidestTypicalLabel[] = "-1.23e-10";

struct StrainRange {
  double lo = 0.0;
  double hi = 0.0;
};

StrainRange resolve_strain_range(const FoldingSequence& sequence, const RenderOptions& options) {
  const std::array<double, 2> automatic = sequence_strain_range(sequence);
  return {options.strain_min.value_or(automatic[0]), options.strain_max.value_or(automatic[1])};
}

/// Unnormalized face normals (length = twice the area), #F by 3.
Eigen::MatrixX3d face_normals(const VertexMatrix& positions, const FaceMatrix& faces) {
  Eigen::MatrixX3d normals(faces.rows(), 3);
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    const Eigen::Vector3d p0 = positions.row(faces(f, 0));
    const Eigen::Vector3d p1 = positions.row(faces(f, 1));
    const Eigen::Vector3d p2 = positions.row(faces(f, 2));
    normals.row(f) = (p1 - p0).cross(p2 - p0).transpose();
  }
  return normals;
}

/// Area-weighted unit vertex normals, #V by 3 (zero rows for vertices in no face).
Eigen::MatrixX3d face_weighted_vertex_normals(const Eigen::MatrixX3d& face_normal,
                                              const FaceMatrix& faces, Eigen::Index vertex_count) {
  Eigen::MatrixX3d normals = Eigen::MatrixX3d::Zero(vertex_count, 3);
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    for (int corner = 0; corner < 3; ++corner) normals.row(faces(f, corner)) += face_normal.row(f);
  }
  for (Eigen::Index v = 0; v < vertex_count; ++v) {
    const double length = normals.row(v).norm();
    if (length > 0.0) normals.row(v) /= length;
  }
  return normals;
}

Eigen::Vector3d as_vector(Rgb colour) { return {colour.r * 1.0, colour.g * 1.0, colour.b * 1.0}; }

double lighting(const RenderOptions& options, const Eigen::Vector3d& unit_normal,
                const Eigen::Vector3d& light) {
  return options.ambient + options.diffuse * std::max(0.0, unit_normal.dot(light));
}

void draw_mesh(Image& image, DepthBuffer& depth, const Viewport& viewport,
               const FoldingSequence& sequence, int frame, const RenderOptions& options,
               const StrainRange& range) {
  const std::array<Eigen::Vector3d, 2> box = sequence_bounding_box(sequence);
  const OrthoCamera camera = fit_camera(box, options.view_direction, viewport, kFitMarginFraction);
  const FoldingFrame& data = sequence.frames[static_cast<size_t>(frame)];
  const VertexMatrix& positions = data.positions;
  const FaceMatrix& faces = sequence.faces;

  const Eigen::Vector3d toward_eye = -camera.forward;
  Eigen::Vector3d light = options.light_direction.x() * camera.right +
                          options.light_direction.y() * camera.up +
                          options.light_direction.z() * toward_eye;
  if (light.norm() > 0.0) light.normalize();

  const Eigen::MatrixX3d face_normal = face_normals(positions, faces);
  const Eigen::MatrixX3d vertex_normal =
      options.shading == Shading::kGouraud
          ? face_weighted_vertex_normals(face_normal, faces, positions.rows())
          : Eigen::MatrixX3d();
  std::vector<Eigen::Vector3d> screen(static_cast<size_t>(positions.rows()));
  for (Eigen::Index v = 0; v < positions.rows(); ++v) {
    screen[static_cast<size_t>(v)] = project(camera, positions.row(v).transpose());
  }

  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    const Eigen::Vector3d normal = face_normal.row(f).transpose();
    const double length = normal.norm();
    if (length == 0.0) continue;
    const bool front = normal.dot(toward_eye) >= 0.0;
    const double side = front ? 1.0 : -1.0;  // two-sided: light the side that is seen
    const Rgb base = front ? strain_colour(normalized(data.face_strain(f), range.lo, range.hi))
                           : options.back_face_colour;
    const double flat_light = lighting(options, side * normal / length, light);
    std::array<ScreenVertex, 3> corners;
    for (int corner = 0; corner < 3; ++corner) {
      const int v = faces(f, corner);
      double intensity = flat_light;
      if (options.shading == Shading::kGouraud && vertex_normal.row(v).squaredNorm() > 0.0) {
        intensity = lighting(options, side * vertex_normal.row(v).transpose(), light);
      }
      corners[static_cast<size_t>(corner)] = {screen[static_cast<size_t>(v)],
                                              intensity * as_vector(base)};
    }
    fill_triangle(image, depth, corners);
  }

  if (!options.draw_edges) return;
  const double depth_extent = (box[1] - box[0]).norm();
  const double bias = kEdgeDepthBiasFraction * depth_extent;
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    for (int corner = 0; corner < 3; ++corner) {
      draw_depth_tested_line(image, depth, screen[static_cast<size_t>(faces(f, corner))],
                             screen[static_cast<size_t>(faces(f, (corner + 1) % 3))],
                             options.edge_colour, bias);
    }
  }
}

std::string coefficient_label(double coefficient) {
  return "c = " + format_number(coefficient, kLabelSignificantDigits);
}

int colour_bar_panel_width(const StrainRange& range, const RenderOptions& options) {
  const int s = options.text_scale;
  const int label_width = std::max({text_width(format_number(range.lo, kLabelSignificantDigits), s),
                                    text_width(format_number(range.hi, kLabelSignificantDigits), s),
                                    text_width(kWidestTypicalLabel, s)});
  const int bar_and_labels = kBarWidthFontPx * s + kPaddingFontPx * s + label_width;
  return std::max(bar_and_labels, text_width(kColourBarTitle, s)) + 2 * kPaddingFontPx * s;
}

/// Vertical bar, max at the top, with the max and min labels beside its ends.
void draw_colour_bar(Image& image, const Viewport& panel, const StrainRange& range,
                     const RenderOptions& options) {
  const int s = options.text_scale;
  const int padding = kPaddingFontPx * s;
  const int left = panel.x + padding;
  draw_text(image, left, panel.y + padding, kColourBarTitle, kTextColour, s);
  const int top = panel.y + 2 * padding + text_height(s);
  const int bottom = panel.y + panel.height - 2 * padding;
  const int bar_width = kBarWidthFontPx * s;
  const int bar_height = bottom - top;
  if (bar_height <= 0) return;
  for (int row = 0; row < bar_height; ++row) {
    const double t = bar_height > 1 ? 1.0 - static_cast<double>(row) / (bar_height - 1) : 0.0;
    fill_rect(image, left, top + row, bar_width, 1, strain_colour(t));
  }
  draw_rect_outline(image, left - 1, top - 1, bar_width + 2, bar_height + 2, kTextColour);
  const int label_x = left + bar_width + padding;
  draw_text(image, label_x, top, format_number(range.hi, kLabelSignificantDigits), kTextColour, s);
  draw_text(image, label_x, bottom - text_height(s),
            format_number(range.lo, kLabelSignificantDigits), kTextColour, s);
}

/// Draws the frame's mesh and label into the tile.
void draw_tile(Image& image, DepthBuffer& depth, const Viewport& tile,
               const FoldingSequence& sequence, int frame, const RenderOptions& options,
               const StrainRange& range) {
  const int s = options.text_scale;
  const int padding = kPaddingFontPx * s;
  Viewport mesh_area = tile;
  if (options.show_label) {
    const int band = text_height(s) + 2 * padding;
    mesh_area.y += band;
    mesh_area.height = std::max(1, mesh_area.height - band);
  }
  draw_mesh(image, depth, mesh_area, sequence, frame, options, range);
  if (options.show_label) {
    draw_text(image, tile.x + padding, tile.y + padding,
              coefficient_label(sequence.frames[static_cast<size_t>(frame)].coefficient),
              kTextColour, s);
  }
}

}  // namespace

Image render_frame(const FoldingSequence& sequence, int frame, const RenderOptions& options) {
  const bool frame_ok = frame >= 0 && static_cast<size_t>(frame) < sequence.frames.size();
  const bool sequence_ok = validate_folding_sequence(sequence).ok();
  assert(frame_ok && sequence_ok);
  Image image = make_image(options.width, options.height, options.background);
  if (!frame_ok || !sequence_ok) return image;  // release builds: background only, no UB
  DepthBuffer depth = make_depth_buffer(image);
  const StrainRange range = resolve_strain_range(sequence, options);
  Viewport tile{0, 0, options.width, options.height};
  if (options.show_colour_bar) {
    const int panel_width = std::min(colour_bar_panel_width(range, options), options.width / 2);
    tile.width -= panel_width;
    draw_colour_bar(image, {tile.width, 0, panel_width, options.height}, range, options);
  }
  draw_tile(image, depth, tile, sequence, frame, options, range);
  return image;
}

Image render_filmstrip(const FoldingSequence& sequence, int max_columns,
                       const RenderOptions& options) {
  const bool sequence_ok = validate_folding_sequence(sequence).ok();
  assert(sequence_ok);
  const int frame_count = sequence_ok ? static_cast<int>(sequence.frames.size()) : 0;
  const int columns = std::min(frame_count, std::max(1, max_columns));
  const int rows = columns > 0 ? (frame_count + columns - 1) / columns : 0;
  const int s = options.text_scale;
  const int padding = kPaddingFontPx * s;
  if (options.width <= 0 || options.height <= 0) return Image{};
  const int title_band = sequence.title.empty() ? 0 : text_height(s) + 2 * padding;
  const StrainRange range = resolve_strain_range(sequence, options);
  const int panel_width = options.show_colour_bar ? colour_bar_panel_width(range, options) : 0;
  const int grid_height = std::max(rows, 1) * options.height;
  Image image = make_image(columns * options.width + panel_width, title_band + grid_height,
                           options.background);
  if (image.width == 0) return image;
  DepthBuffer depth = make_depth_buffer(image);
  if (title_band > 0) draw_text(image, padding, padding, sequence.title, kTextColour, s);
  for (int k = 0; k < frame_count; ++k) {
    const Viewport tile{(k % columns) * options.width, title_band + (k / columns) * options.height,
                        options.width, options.height};
    draw_tile(image, depth, tile, sequence, k, options, range);
    if (k % columns > 0) fill_rect(image, tile.x, tile.y, 1, tile.height, kTileSeparatorColour);
    if (k / columns > 0) fill_rect(image, tile.x, tile.y, tile.width, 1, kTileSeparatorColour);
  }
  if (options.show_colour_bar) {
    draw_colour_bar(image, {columns * options.width, title_band, panel_width, grid_height}, range,
                    options);
  }
  return image;
}

}  // namespace modalfold
