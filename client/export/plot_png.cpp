#include "client/export/plot_png.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>

#include "client/export/bitmap_font.h"
#include "client/export/plot_axis.h"
#include "client/export/raster_lines.h"

namespace modalfold {
namespace {

/// Okabe-Ito colours (blue, vermillion, bluish green, reddish purple): distinct for
/// colour-blind readers and on grey-scale print.
constexpr std::array<Rgb, kMaxPlotSeries> kSeriesColours{{
    {0, 114, 178},
    {213, 94, 0},
    {0, 158, 115},
    {204, 121, 167},
}};
constexpr int kLineThicknessPx = 2;
constexpr int kDashLengthPx = 8;
/// Marker side = 2 * line thickness + 1, so markers read as points, not line thickening.
constexpr int kMarkerSizePx = 2 * kLineThicknessPx + 1;
/// Layout in font pixels (times PlotSpec::text_scale).
constexpr int kTickLengthFontPx = 3;
constexpr int kLegendSampleFontPx = 12;
constexpr Rgb kAxisColour{30, 30, 30};
constexpr Rgb kGridColour{228, 228, 228};
constexpr Rgb kLegendBorderColour{160, 160, 160};
constexpr char kRightAxisSuffix[] = " (right)";

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
};

struct PlotArea {
  int x0 = 0;  ///< left pixel column
  int y0 = 0;  ///< top pixel row
  int x1 = 0;  ///< right pixel column
  int y1 = 0;  ///< bottom pixel row
  double px(const PlotAxis& axis, double value) const {
    return x0 + axis_fraction(axis, value) * (x1 - x0);
  }
  double py(const PlotAxis& axis, double value) const {
    return y1 - axis_fraction(axis, value) * (y1 - y0);
  }
};

size_t drawn_series_count(const PlotSpec& spec) {
  return std::min(spec.series.size(), static_cast<size_t>(kMaxPlotSeries));
}

size_t point_count(const PlotSeries& series) { return std::min(series.x.size(), series.y.size()); }

bool plottable(double value, bool log) { return std::isfinite(value) && (!log || value > 0.0); }

PlotAxis make_axis(const Range& range, bool log) {
  return log ? make_log_axis(range.lo, range.hi) : make_linear_axis(range.lo, range.hi);
}

int widest_label(const PlotAxis& axis, int scale) {
  int widest = 0;
  for (const std::string& label : axis.labels) widest = std::max(widest, text_width(label, scale));
  return widest;
}

void draw_series(Image& image, const PlotArea& area, const PlotAxis& x_axis, const PlotAxis& y_axis,
                 const PlotSeries& series, Rgb colour) {
  const LineStyle style{colour, kLineThicknessPx, series.dashed ? kDashLengthPx : 0};
  std::vector<PixelPoint> run;
  auto flush = [&] {
    if (run.size() > 1) draw_polyline(image, run, style);
    run.clear();
  };
  for (size_t i = 0; i < point_count(series); ++i) {
    if (!std::isfinite(series.x[i]) || !plottable(series.y[i], y_axis.log)) {
      flush();
      continue;
    }
    const PixelPoint p{area.px(x_axis, series.x[i]), area.py(y_axis, series.y[i])};
    run.push_back(p);
    if (series.markers) {
      fill_rect(image, static_cast<int>(std::floor(p[0])) - kMarkerSizePx / 2,
                static_cast<int>(std::floor(p[1])) - kMarkerSizePx / 2, kMarkerSizePx,
                kMarkerSizePx, colour);
    }
  }
  flush();
}

/// Ticks and labels of a y axis on the left (side = -1) or right (side = +1) edge.
void draw_y_ticks(Image& image, const PlotArea& area, const PlotAxis& axis, int side, int scale) {
  const int tick = kTickLengthFontPx * scale;
  const int padding = kPaddingFontPx * scale;
  const int edge = side < 0 ? area.x0 : area.x1;
  for (const double minor : axis.minor_ticks) {
    const int y = static_cast<int>(std::lround(area.py(axis, minor)));
    fill_rect(image, side < 0 ? edge - tick / 2 : edge + 1, y, tick / 2, 1, kAxisColour);
  }
  for (size_t i = 0; i < axis.ticks.size(); ++i) {
    const int y = static_cast<int>(std::lround(area.py(axis, axis.ticks[i])));
    fill_rect(image, side < 0 ? edge - tick : edge + 1, y, tick, 1, kAxisColour);
    const int width = text_width(axis.labels[i], scale);
    const int x = side < 0 ? edge - tick - padding / 2 - width : edge + tick + padding / 2;
    draw_text(image, x, y - text_height(scale) / 2, axis.labels[i], kAxisColour, scale);
  }
}

void draw_x_ticks(Image& image, const PlotArea& area, const PlotAxis& axis, int scale) {
  const int tick = kTickLengthFontPx * scale;
  const int padding = kPaddingFontPx * scale;
  for (size_t i = 0; i < axis.ticks.size(); ++i) {
    const int x = static_cast<int>(std::lround(area.px(axis, axis.ticks[i])));
    fill_rect(image, x, area.y1 + 1, 1, tick, kAxisColour);
    draw_text(image, x - text_width(axis.labels[i], scale) / 2, area.y1 + tick + padding / 2,
              axis.labels[i], kAxisColour, scale);
  }
}

void draw_grid(Image& image, const PlotArea& area, const PlotAxis& x_axis, const PlotAxis& y_axis) {
  for (const double t : x_axis.ticks) {
    const int x = static_cast<int>(std::lround(area.px(x_axis, t)));
    fill_rect(image, x, area.y0, 1, area.y1 - area.y0, kGridColour);
  }
  for (const double t : y_axis.ticks) {
    const int y = static_cast<int>(std::lround(area.py(y_axis, t)));
    fill_rect(image, area.x0, y, area.x1 - area.x0, 1, kGridColour);
  }
}

/// Pixels in the rectangle that data was drawn on (neither background nor grid).
int covered_pixels(const Image& image, int x, int y, int w, int h) {
  int count = 0;
  for (int py = std::max(y, 0); py < std::min(y + h, image.height); ++py) {
    for (int px = std::max(x, 0); px < std::min(x + w, image.width); ++px) {
      const Rgb c = get_pixel(image, px, py);
      count += (c == kWhite || c == kGridColour) ? 0 : 1;
    }
  }
  return count;
}

/// Legend box in the plot corner that hides the fewest drawn data pixels (ties: top left,
/// top right, bottom right, bottom left). Call after the series are drawn.
void draw_legend(Image& image, const PlotArea& area, const PlotSpec& spec, int scale) {
  const size_t count = drawn_series_count(spec);
  if (count == 0) return;
  const int padding = kPaddingFontPx * scale;
  const int sample = kLegendSampleFontPx * scale;
  const int row_height = text_height(scale) + padding;
  std::vector<std::string> labels;
  int widest = 0;
  for (size_t i = 0; i < count; ++i) {
    const PlotSeries& series = spec.series[i];
    labels.push_back(series.label + (series.right_axis ? kRightAxisSuffix : ""));
    widest = std::max(widest, text_width(labels.back(), scale));
  }
  const int box_w = 3 * padding + sample + widest;
  const int box_h = padding + static_cast<int>(count) * row_height;
  const int left = area.x0 + padding;
  const int right = area.x1 - padding - box_w;
  const int top = area.y0 + padding;
  const int bottom = area.y1 - padding - box_h;
  const std::array<std::array<int, 2>, 4> corners{
      {{left, top}, {right, top}, {right, bottom}, {left, bottom}}};
  int box_x = left;
  int box_y = top;
  int least = std::numeric_limits<int>::max();
  for (const auto& [x, y] : corners) {
    const int covered = covered_pixels(image, x, y, box_w, box_h);
    if (covered < least) {
      least = covered;
      box_x = x;
      box_y = y;
    }
  }
  fill_rect(image, box_x, box_y, box_w, box_h, kWhite);
  draw_rect_outline(image, box_x, box_y, box_w, box_h, kLegendBorderColour);
  for (size_t i = 0; i < count; ++i) {
    const int row_y = box_y + padding + static_cast<int>(i) * row_height;
    const double mid_y = row_y + text_height(scale) / 2.0;
    const PlotSeries& series = spec.series[i];
    const LineStyle style{kSeriesColours[i], kLineThicknessPx,
                          series.dashed ? kDashLengthPx / 2 : 0};
    draw_line(image, {box_x + padding + 0.0, mid_y}, {box_x + padding + sample + 0.0, mid_y},
              style);
    if (series.markers) {
      fill_rect(image, box_x + padding + sample / 2 - kMarkerSizePx / 2,
                static_cast<int>(mid_y) - kMarkerSizePx / 2, kMarkerSizePx, kMarkerSizePx,
                kSeriesColours[i]);
    }
    draw_text(image, box_x + 2 * padding + sample, row_y, labels[i], kAxisColour, scale);
  }
}

}  // namespace

Image plot_lines(const PlotSpec& spec) {
  assert(spec.width > 0 && spec.height > 0);
  const int s = std::max(1, spec.text_scale);
  const int padding = kPaddingFontPx * s;
  const int tick = kTickLengthFontPx * s;
  Image image = make_image(spec.width, spec.height, kWhite);

  Range x_range;
  Range left_range;
  Range right_range;
  bool has_right = false;
  for (size_t k = 0; k < drawn_series_count(spec); ++k) {
    const PlotSeries& series = spec.series[k];
    has_right = has_right || series.right_axis;
    const bool log = series.right_axis ? spec.log_y_right : spec.log_y;
    for (size_t i = 0; i < point_count(series); ++i) {
      if (!std::isfinite(series.x[i]) || !plottable(series.y[i], log)) continue;
      x_range.add(series.x[i]);
      (series.right_axis ? right_range : left_range).add(series.y[i]);
    }
  }
  const PlotAxis x_axis = make_linear_axis(x_range.lo, x_range.hi);
  const PlotAxis left_axis = make_axis(left_range, spec.log_y);
  const PlotAxis right_axis = make_axis(right_range, spec.log_y_right);

  const int line = text_height(s);
  PlotArea area;
  area.x0 = padding + (spec.y_label.empty() ? 0 : line + padding) + widest_label(left_axis, s) +
            tick + padding;
  const int right_margin = has_right ? tick + padding + widest_label(right_axis, s) + padding +
                                           (spec.y_right_label.empty() ? 0 : line + padding)
                                     : padding + text_width(x_axis.labels.back(), s) / 2;
  area.x1 = spec.width - 1 - right_margin;
  area.y0 = padding + (spec.title.empty() ? 0 : line + padding) + line / 2;
  area.y1 = spec.height - 1 -
            (tick + padding + line + (spec.x_label.empty() ? 0 : padding + line) + padding);
  if (area.x1 <= area.x0 || area.y1 <= area.y0) return image;  // too small to hold a plot

  draw_grid(image, area, x_axis, left_axis);
  for (size_t k = 0; k < drawn_series_count(spec); ++k) {
    const PlotSeries& series = spec.series[k];
    draw_series(image, area, x_axis, series.right_axis ? right_axis : left_axis, series,
                kSeriesColours[k]);
  }
  draw_rect_outline(image, area.x0, area.y0, area.x1 - area.x0 + 1, area.y1 - area.y0 + 1,
                    kAxisColour);
  draw_x_ticks(image, area, x_axis, s);
  draw_y_ticks(image, area, left_axis, -1, s);
  if (has_right) draw_y_ticks(image, area, right_axis, +1, s);

  if (!spec.title.empty()) {
    draw_text(image, (spec.width - text_width(spec.title, s)) / 2, padding, spec.title, kAxisColour,
              s);
  }
  if (!spec.x_label.empty()) {
    draw_text(image, (area.x0 + area.x1 - text_width(spec.x_label, s)) / 2,
              spec.height - padding - line, spec.x_label, kAxisColour, s);
  }
  const int plot_mid_y = (area.y0 + area.y1) / 2;
  if (!spec.y_label.empty()) {
    draw_text_vertical(image, padding, plot_mid_y - text_width(spec.y_label, s) / 2, spec.y_label,
                       kAxisColour, s);
  }
  if (has_right && !spec.y_right_label.empty()) {
    draw_text_vertical(image, spec.width - padding - line,
                       plot_mid_y - text_width(spec.y_right_label, s) / 2, spec.y_right_label,
                       kAxisColour, s);
  }
  draw_legend(image, area, spec, s);
  return image;
}

}  // namespace modalfold
