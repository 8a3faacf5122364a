#include "perception/line_plot.h"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/png_canvas.h"
#include "perception/plot_axes.h"

namespace v2v::perception {

Status WriteLinePlotPng(const std::vector<LineSeries>& series, const std::string& title, const std::string& x_label,
                        const std::string& y_label, const std::string& path) {
  double x_lo = 1e300, x_hi = -1e300, y_lo = 100, y_hi = 0;
  for (const auto& s : series) {
    if (s.x.size() != s.y.size()) return InvalidArgumentError("line plot: x and y differ in length for " + s.name);
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x_lo = std::min(x_lo, s.x[i]), x_hi = std::max(x_hi, s.x[i]);
      y_lo = std::min(y_lo, s.y[i]), y_hi = std::max(y_hi, s.y[i]);
    }
  }
  if (x_hi < x_lo) return InvalidArgumentError("line plot: no points");
  if (x_hi == x_lo) x_hi = x_lo + 1;
  y_lo = std::max(0.0, std::floor((y_lo - 2) / 5) * 5);
  y_hi = std::min(100.0, std::ceil((y_hi + 2) / 5) * 5);
  if (y_hi <= y_lo) y_hi = y_lo + 5;
  const int w = 720, h = 520, left = 70, right = 20, top = 50, bottom = 60;
  PngCanvas canvas(w, h);
  cairo_t* cr = canvas.cr();
  const double pw = w - left - right, ph = h - top - bottom;
  auto px = [&](double x) { return left + (x - x_lo) / (x_hi - x_lo) * pw; };
  auto py = [&](double a) { return top + (1.0 - (a - y_lo) / (y_hi - y_lo)) * ph; };
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 12);
  cairo_set_line_width(cr, 1);
  // Ticks at the x values of the first series (the study's levels).
  if (!series.empty())
    for (double x : series[0].x) {
      cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
      cairo_move_to(cr, px(x), py(y_lo));
      cairo_line_to(cr, px(x), py(y_hi));
      cairo_stroke(cr);
      char t[32];
      std::snprintf(t, sizeof(t), "%g", x);
      cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
      cairo_move_to(cr, px(x) - 10, py(y_lo) + 16);
      cairo_show_text(cr, t);
    }
  const PlotArea area{left, top, pw, ph};
  DrawPercentAxis(cr, area, y_lo, y_hi, py);
  cairo_set_font_size(cr, 15);
  cairo_move_to(cr, left, 28);
  cairo_show_text(cr, title.c_str());
  DrawAxisLabels(cr, area, h, 0.4, x_label, y_label);
  cairo_set_font_size(cr, 12);
  auto color = [&](size_t s) { return kSeriesColors[(series[s].color >= 0 ? static_cast<size_t>(series[s].color) : s) % 5]; };
  const double dash[] = {6, 4};
  for (size_t s = 0; s < series.size(); ++s) {
    const double* col = color(s);
    cairo_set_source_rgb(cr, col[0], col[1], col[2]);
    cairo_set_line_width(cr, 2);
    cairo_set_dash(cr, dash, series[s].dashed ? 2 : 0, 0);
    for (size_t i = 0; i < series[s].x.size(); ++i) {
      if (i == 0) cairo_move_to(cr, px(series[s].x[i]), py(series[s].y[i]));
      else cairo_line_to(cr, px(series[s].x[i]), py(series[s].y[i]));
    }
    cairo_stroke(cr);
    cairo_set_dash(cr, dash, 0, 0);
    for (size_t i = 0; i < series[s].x.size(); ++i) {
      cairo_arc(cr, px(series[s].x[i]), py(series[s].y[i]), 4, 0, 6.2832);
      cairo_fill(cr);
    }
  }
  // The legend last, on a white box, so lines near the top do not run through it.
  cairo_set_source_rgba(cr, 1, 1, 1, 0.9);
  cairo_rectangle(cr, left + pw - 178, top + 2, 170, 18.0 * static_cast<double>(series.size()) + 4);
  cairo_fill(cr);
  for (size_t s = 0; s < series.size(); ++s) {
    const double* col = color(s);
    cairo_set_source_rgb(cr, col[0], col[1], col[2]);
    const double y = top + 12 + 18.0 * static_cast<double>(s) - 4;
    cairo_set_line_width(cr, 3);
    cairo_set_dash(cr, dash, series[s].dashed ? 2 : 0, 0);
    cairo_move_to(cr, left + pw - 172, y);
    cairo_line_to(cr, left + pw - 156, y);
    cairo_stroke(cr);
    cairo_set_dash(cr, dash, 0, 0);
    cairo_move_to(cr, left + pw - 152, top + 12 + 18.0 * static_cast<double>(s));
    cairo_show_text(cr, series[s].name.c_str());
  }
  return canvas.WritePng(path);
}

}  // namespace v2v::perception
