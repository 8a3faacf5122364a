#include "sim/bev_render.h"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/png_canvas.h"
#include "sim/labels.h"

namespace v2v::sim {
namespace {

struct Rgb {
  double r, g, b;
};
// Distinct, colour-blind-friendly hues (Okabe-Ito, then a few more).
const Rgb kPalette[] = {{0.00, 0.62, 0.89}, {0.90, 0.62, 0.00}, {0.80, 0.47, 0.65}, {0.34, 0.71, 0.91},
                        {0.94, 0.89, 0.26}, {0.84, 0.37, 0.00}, {0.60, 0.80, 0.30}, {0.70, 0.55, 0.95}};
Rgb SdvColor(size_t i) { return kPalette[i % (sizeof(kPalette) / sizeof(kPalette[0]))]; }

class Panel {
 public:
  Panel(cairo_t* cr, double x0, double y0, const BevRenderOptions& o) : cr_(cr), x0_(x0), y0_(y0), o_(o) {}
  // Ego frame (x forward = right, y left = up) to pixels.
  double Px(double x) const { return x0_ + (x + o_.half_x_m) * o_.pixels_per_m; }
  double Py(double y) const { return y0_ + (o_.half_y_m - y) * o_.pixels_per_m; }
  void Polygon(const std::array<Eigen::Vector2d, 4>& c) {
    cairo_move_to(cr_, Px(c[0].x()), Py(c[0].y()));
    for (int i = 1; i < 4; ++i) cairo_line_to(cr_, Px(c[static_cast<size_t>(i)].x()), Py(c[static_cast<size_t>(i)].y()));
    cairo_close_path(cr_);
  }
  void Clip() {
    cairo_rectangle(cr_, x0_, y0_, 2 * o_.half_x_m * o_.pixels_per_m, 2 * o_.half_y_m * o_.pixels_per_m);
    cairo_clip(cr_);
  }

 private:
  cairo_t* cr_;
  double x0_, y0_;
  const BevRenderOptions& o_;
};

void DrawPanel(cairo_t* cr, Panel& p, const Scene& scene, const FrameLabels& labels, const std::vector<LidarSweep>& sweeps,
               size_t num_sweeps, const std::vector<int>& sdvs, const char* title, const BevRenderOptions& o,
               const std::vector<RotatedBox>& detections) {
  cairo_save(cr);
  p.Clip();
  cairo_set_source_rgb(cr, 0.08, 0.08, 0.10);
  cairo_paint(cr);
  const Se2 to_ego = labels.ego_pose.inverse();
  // Buildings.
  cairo_set_source_rgb(cr, 0.27, 0.27, 0.30);
  for (const OrientedBox3& b : scene.city.buildings) {
    p.Polygon(b.footprint.Transformed(to_ego).Corners());
    cairo_fill(cr);
  }
  // Points: each SDV's sweep is in its own frame at its own start; bring it to the ego frame.
  std::vector<int> hits(scene.actors.size(), 0);
  for (size_t i = 0; i < num_sweeps; ++i) {
    const Rgb c = SdvColor(i);
    cairo_set_source_rgba(cr, c.r, c.g, c.b, 0.85);
    const Se2 sdv_to_ego = to_ego * sweeps[i].pose.ToSe2();
    for (const LidarPoint& pt : sweeps[i].points) {
      if (pt.hit >= 0) ++hits[static_cast<size_t>(pt.hit)];
      if (pt.hit == kHitGround && ((&pt - sweeps[i].points.data()) % 3 != 0)) continue;  // thin the ground
      const Eigen::Vector2d q = sdv_to_ego * Eigen::Vector2d(pt.x, pt.y);
      cairo_rectangle(cr, p.Px(q.x()) - 0.6, p.Py(q.y()) - 0.6, 1.2, 1.2);
    }
    cairo_fill(cr);
  }
  // Ground-truth boxes: green if the panel's sweeps hit them, red if not.
  cairo_set_line_width(cr, 1.5);
  for (const ObjectLabel& ob : labels.objects) {
    if (ob.is_sdv) continue;
    const bool seen = hits[static_cast<size_t>(ob.actor)] > 0;
    cairo_set_source_rgb(cr, seen ? 0.2 : 0.95, seen ? 0.9 : 0.2, seen ? 0.3 : 0.2);
    p.Polygon(ob.box.Corners());
    cairo_stroke(cr);
  }
  // SDVs whose sweeps this panel leaves out are ordinary vehicles here: grey outlines.
  cairo_set_source_rgb(cr, 0.6, 0.6, 0.6);
  for (size_t i = num_sweeps; i < sdvs.size(); ++i) {
    p.Polygon(scene.BoxAt(sdvs[i], labels.time).Transformed(to_ego).Corners());
    cairo_stroke(cr);
  }
  // The panel's SDVs: filled in the colour of their points.
  for (size_t i = 0; i < num_sweeps; ++i) {
    const int id = sdvs[i];
    const RotatedBox b = scene.BoxAt(id, labels.time).Transformed(to_ego);
    const Rgb c = SdvColor(i);
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    p.Polygon(b.Corners());
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_stroke(cr);
  }
  cairo_set_source_rgb(cr, 0.2, 0.85, 1.0);
  cairo_set_line_width(cr, 2.0);
  for (const RotatedBox& b : detections) {
    p.Polygon(b.Corners());
    cairo_stroke(cr);
  }
  cairo_set_line_width(cr, 1.5);
  // The ego's candidate range and the evaluation region.
  cairo_set_source_rgba(cr, 1, 1, 1, 0.6);
  const double dash[] = {6.0, 4.0};
  cairo_set_dash(cr, dash, 2, 0);
  cairo_arc(cr, p.Px(0), p.Py(0), scene.config.sdv.candidate_radius_m * o.pixels_per_m, 0, 2 * M_PI);
  cairo_stroke(cr);
  cairo_set_source_rgba(cr, 0.9, 0.9, 0.4, 0.6);
  const EvalRegion region;
  cairo_rectangle(cr, p.Px(-region.x_half), p.Py(region.y_half), 2 * region.x_half * o.pixels_per_m,
                  2 * region.y_half * o.pixels_per_m);
  cairo_stroke(cr);
  cairo_set_dash(cr, nullptr, 0, 0);
  // Title and counts.
  int seen = 0, total = 0;
  for (const ObjectLabel& ob : labels.objects) {
    if (ob.is_sdv) continue;
    ++total;
    seen += hits[static_cast<size_t>(ob.actor)] > 0;
  }
  char text[256];
  std::snprintf(text, sizeof(text), "%s: %d of %d vehicles hit by LiDAR", title, seen, total);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
  cairo_set_font_size(cr, 18);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_move_to(cr, p.Px(-o.half_x_m) + 10, p.Py(o.half_y_m) + 26);
  cairo_show_text(cr, text);
  cairo_restore(cr);
}

}  // namespace

Status RenderBevPng(const Scene& scene, int frame, const std::vector<LidarSweep>& sweeps, const std::string& png_path,
                    const BevRenderOptions& o) {
  if (sweeps.empty()) return InvalidArgumentError("render needs at least the ego's sweep");
  std::vector<int> sdvs;
  for (const LidarSweep& s : sweeps) sdvs.push_back(s.sdv);
  const FrameLabels labels = LabelFrame(scene, frame, sdvs[0], sdvs);
  const double pw = 2 * o.half_x_m * o.pixels_per_m, ph = 2 * o.half_y_m * o.pixels_per_m;
  const int panels = o.both_panels ? 2 : 1;
  const double gap = 12, footer = 34;
  const int width = static_cast<int>(panels * pw + (panels - 1) * gap), height = static_cast<int>(ph + footer);
  PngCanvas canvas(width, height, 0, 0, 0);
  cairo_t* cr = canvas.cr();
  double x = 0;
  if (o.both_panels) {
    Panel ego(cr, 0, 0, o);
    DrawPanel(cr, ego, scene, labels, sweeps, 1, sdvs, "ego only", o, {});
    x = pw + gap;
  }
  Panel all(cr, x, 0, o);
  char title[64];
  std::snprintf(title, sizeof(title), "all %zu SDVs", sweeps.size());
  DrawPanel(cr, all, scene, labels, sweeps, sweeps.size(), sdvs, title, o, o.detections);
  char footer_text[384];
  std::snprintf(footer_text, sizeof(footer_text),
                "seed %llu  frame %d  t=%.3f s  |  ego frame, x right  |  dashed circle: 70 m candidate range, "
                "yellow: evaluation region  |  green: hit, red: no LiDAR point%s%s",
                static_cast<unsigned long long>(scene.seed), frame, labels.time.seconds(),
                o.detections.empty() ? "" : "  |  cyan: ", o.detections.empty() ? "" : o.detections_label.c_str());
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 14);
  cairo_text_extents_t ext;
  cairo_text_extents(cr, footer_text, &ext);
  if (ext.width > width - 20) cairo_set_font_size(cr, 14 * (width - 20) / ext.width);  // fit one line
  cairo_set_source_rgb(cr, 0.85, 0.85, 0.85);
  cairo_move_to(cr, 10, ph + 22);
  cairo_show_text(cr, footer_text);
  return canvas.WritePng(png_path);
}

}  // namespace v2v::sim
