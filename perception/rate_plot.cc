#include "perception/rate_plot.h"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/png_canvas.h"
#include "perception/plot_axes.h"

namespace v2v::perception {

Status WriteRateAccuracyPng(const std::vector<RateSeries>& series, const std::vector<RateReference>& refs,
                            const std::string& y_label, const std::string& path) {
  double x_lo = 1e18, x_hi = 0, y_lo = 100, y_hi = 0;
  for (const auto& s : series)
    for (const auto& p : s.points) {
      if (p.bytes <= 0) continue;
      x_lo = std::min(x_lo, p.bytes), x_hi = std::max(x_hi, p.bytes);
      y_lo = std::min(y_lo, p.accuracy), y_hi = std::max(y_hi, p.accuracy);
    }
  for (const auto& r : refs) y_lo = std::min(y_lo, r.accuracy), y_hi = std::max(y_hi, r.accuracy);
  if (x_hi <= 0) return InvalidArgumentError("rate plot: no points");
  const double lx0 = std::floor(std::log10(x_lo)), lx1 = std::max(lx0 + 1, std::ceil(std::log10(x_hi)));
  y_lo = std::max(0.0, std::floor((y_lo - 2) / 5) * 5);
  y_hi = std::min(100.0, std::ceil((y_hi + 2) / 5) * 5);
  const int w = 720, h = 520, left = 70, right = 20, top = 40, bottom = 60;
  PngCanvas canvas(w, h);
  cairo_t* cr = canvas.cr();
  const double pw = w - left - right, ph = h - top - bottom;
  auto px = [&](double bytes) { return left + (std::log10(bytes) - lx0) / (lx1 - lx0) * pw; };
  auto py = [&](double a) { return top + (1.0 - (a - y_lo) / (y_hi - y_lo)) * ph; };
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 12);
  cairo_set_line_width(cr, 1);
  for (double e = lx0; e <= lx1 + 1e-9; e += 1) {
    for (int m = 1; m < 10; ++m) {
      const double b = m * std::pow(10.0, e);
      if (std::log10(b) > lx1 + 1e-9) break;
      cairo_set_source_rgb(cr, m == 1 ? 0.8 : 0.93, m == 1 ? 0.8 : 0.93, m == 1 ? 0.8 : 0.93);
      cairo_move_to(cr, px(b), py(y_lo));
      cairo_line_to(cr, px(b), py(y_hi));
      cairo_stroke(cr);
    }
    char t[32];
    const double b = std::pow(10.0, e);
    if (b >= 1e6) std::snprintf(t, sizeof(t), "%.0f MB", b / 1e6);
    else if (b >= 1e3) std::snprintf(t, sizeof(t), "%.0f KB", b / 1e3);
    else std::snprintf(t, sizeof(t), "%.0f B", b);
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    cairo_move_to(cr, px(b) - (e >= lx1 - 1e-9 ? 44 : 14), py(y_lo) + 16);
    cairo_show_text(cr, t);
  }
  const PlotArea area{left, top, pw, ph};
  DrawPercentAxis(cr, area, y_lo, y_hi, py);
  DrawAxisLabels(cr, area, h, 0.35, "bytes per message (log scale)", y_label);
  cairo_set_font_size(cr, 12);
  int legend = 0;
  for (size_t r = 0; r < refs.size(); ++r) {
    cairo_set_source_rgb(cr, 0.4, 0.4, 0.4);
    const double dash[] = {6, 4};
    cairo_set_dash(cr, dash, 2, 0);
    cairo_move_to(cr, left, py(refs[r].accuracy));
    cairo_line_to(cr, left + pw, py(refs[r].accuracy));
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
    char t[128];
    std::snprintf(t, sizeof(t), "%s: %.1f", refs[r].name.c_str(), refs[r].accuracy);
    cairo_move_to(cr, left + 8, py(refs[r].accuracy) - 5);
    cairo_show_text(cr, t);
  }
  for (size_t s = 0; s < series.size(); ++s) {
    const double* col = kSeriesColors[s % 5];
    std::vector<RatePoint> pts = series[s].points;
    std::sort(pts.begin(), pts.end(), [](const RatePoint& a, const RatePoint& b) { return a.bytes < b.bytes; });
    cairo_set_source_rgb(cr, col[0], col[1], col[2]);
    cairo_set_line_width(cr, 2);
    for (size_t i = 0; i < pts.size(); ++i) {
      if (i == 0) cairo_move_to(cr, px(pts[i].bytes), py(pts[i].accuracy));
      else cairo_line_to(cr, px(pts[i].bytes), py(pts[i].accuracy));
    }
    cairo_stroke(cr);
    for (const auto& p : pts) {
      cairo_arc(cr, px(p.bytes), py(p.accuracy), 4, 0, 6.2832);
      cairo_fill(cr);
      if (!p.label.empty()) {
        cairo_move_to(cr, px(p.bytes) + 6, py(p.accuracy) + 14);
        cairo_show_text(cr, p.label.c_str());
      }
    }
    cairo_move_to(cr, left + pw - 220, top + 20 + 18.0 * legend++);
    cairo_show_text(cr, series[s].name.c_str());
  }
  return canvas.WritePng(path);
}

}  // namespace v2v::perception
