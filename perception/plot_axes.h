// What the accuracy plots of this module draw alike (line_plot.cc, rate_plot.cc): the
// series colours, the percent axis with its grid every 5 points and the plot's frame, and the
// axis labels. Include only from Cairo-using .cc files.
#pragma once

#include <cairo.h>

#include <cstdio>
#include <functional>
#include <string>

namespace v2v::perception {

inline constexpr double kSeriesColors[5][3] = {{0.0, 0.45, 0.7}, {0.84, 0.37, 0.0}, {0.0, 0.62, 0.45}, {0.8, 0.47, 0.65}, {0.35, 0.35, 0.35}};

struct PlotArea {
  double left, top, width, height;  // the frame, in pixels
};

// Grid lines and labels from y_lo to y_hi every 5 (percent), then the frame. `py`: value to pixel row.
inline void DrawPercentAxis(cairo_t* cr, const PlotArea& a, double y_lo, double y_hi, const std::function<double(double)>& py) {
  for (double v = y_lo; v <= y_hi + 1e-9; v += 5) {
    cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
    cairo_move_to(cr, a.left, py(v));
    cairo_line_to(cr, a.left + a.width, py(v));
    cairo_stroke(cr);
    char t[16];
    std::snprintf(t, sizeof(t), "%.0f", v);
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    cairo_move_to(cr, a.left - 26, py(v) + 4);
    cairo_show_text(cr, t);
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_rectangle(cr, a.left, a.top, a.width, a.height);
  cairo_stroke(cr);
}

// The x label under the frame, starting at `x_at` of its width (image height `h`), and the y label rotated at the left.
inline void DrawAxisLabels(cairo_t* cr, const PlotArea& a, double h, double x_at, const std::string& x_label, const std::string& y_label) {
  cairo_set_font_size(cr, 14);
  cairo_move_to(cr, a.left + a.width * x_at, h - 18);
  cairo_show_text(cr, x_label.c_str());
  cairo_save(cr);
  cairo_move_to(cr, 22, a.top + a.height * 0.6);
  cairo_rotate(cr, -1.5707963);
  cairo_show_text(cr, y_label.c_str());
  cairo_restore(cr);
}

}  // namespace v2v::perception
