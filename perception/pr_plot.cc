#include "perception/pr_plot.h"

#include <cairo.h>

#include <cstdio>

#include "core/png_canvas.h"

namespace v2v::perception {

Status WritePrCurvePng(const std::vector<std::pair<std::string, const ApResult*>>& curves, const std::string& path) {
  const int w = 640, h = 520, left = 70, right = 20, top = 40, bottom = 60;
  PngCanvas canvas(w, h);
  cairo_t* cr = canvas.cr();
  const double pw = w - left - right, ph = h - top - bottom;
  auto px = [&](double r) { return left + r * pw; };
  auto py = [&](double p) { return top + (1.0 - p) * ph; };
  // Grid and axes.
  cairo_set_line_width(cr, 1);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 12);
  for (int i = 0; i <= 10; ++i) {
    const double v = i / 10.0;
    cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
    cairo_move_to(cr, px(v), py(0));
    cairo_line_to(cr, px(v), py(1));
    cairo_move_to(cr, px(0), py(v));
    cairo_line_to(cr, px(1), py(v));
    cairo_stroke(cr);
    char t[8];
    std::snprintf(t, sizeof(t), "%.1f", v);
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    cairo_move_to(cr, px(v) - 8, py(0) + 16);
    cairo_show_text(cr, t);
    cairo_move_to(cr, px(0) - 30, py(v) + 4);
    cairo_show_text(cr, t);
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_rectangle(cr, px(0), py(1), pw, ph);
  cairo_stroke(cr);
  cairo_set_font_size(cr, 14);
  cairo_move_to(cr, px(0.45), h - 18);
  cairo_show_text(cr, "recall");
  cairo_save(cr);
  cairo_move_to(cr, 22, py(0.42));
  cairo_rotate(cr, -1.5707963);
  cairo_show_text(cr, "precision");
  cairo_restore(cr);
  // Okabe-Ito: distinguishable with colour-blindness; a sixth curve on repeats the first.
  const double colors[][3] = {{0.0, 0.45, 0.7}, {0.84, 0.37, 0.0}, {0.0, 0.62, 0.45}, {0.8, 0.47, 0.65}, {0.9, 0.62, 0.0}, {0.34, 0.71, 0.91}};
  constexpr size_t kColors = sizeof(colors) / sizeof(colors[0]);
  for (size_t c = 0; c < curves.size(); ++c) {
    const ApResult& r = *curves[c].second;
    const double* col = colors[c % kColors];
    cairo_set_source_rgb(cr, col[0], col[1], col[2]);
    cairo_set_line_width(cr, 2);
    cairo_move_to(cr, px(0), py(r.curve.precision.empty() ? 0 : r.curve.precision.front()));
    for (size_t i = 0; i < r.curve.recall.size(); ++i) cairo_line_to(cr, px(r.curve.recall[i]), py(r.curve.precision[i]));
    cairo_stroke(cr);
    char label[128];
    std::snprintf(label, sizeof(label), "%s: AP %.1f", curves[c].first.c_str(), 100 * r.ap);
    // The legend grows upwards from the bottom-left corner, inside the axes.
    cairo_move_to(cr, px(0.05), py(0.04) - 18.0 * static_cast<double>(curves.size() - 1 - c));
    cairo_show_text(cr, label);
  }
  return canvas.WritePng(path);
}

}  // namespace v2v::perception
