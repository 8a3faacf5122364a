// PngCanvas: a Cairo RGB image filled with a background colour, drawn on through cr() and
// written as PNG atomically (temp file + rename). Every picture this project writes (BEV
// renders, PR / rate / line plots) goes through it. Header-only; include only from .cc files
// of targets that link Cairo.
#pragma once

#include <cairo.h>

#include <string>

#include "core/atomic_file.h"
#include "core/status.h"

namespace v2v {

class PngCanvas {
 public:
  PngCanvas(int width, int height, double r = 1, double g = 1, double b = 1)
      : surface_(cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height)), cr_(cairo_create(surface_)) {
    cairo_set_source_rgb(cr_, r, g, b);
    cairo_paint(cr_);
  }
  ~PngCanvas() {
    cairo_destroy(cr_);
    cairo_surface_destroy(surface_);
  }
  PngCanvas(const PngCanvas&) = delete;
  PngCanvas& operator=(const PngCanvas&) = delete;

  cairo_t* cr() const { return cr_; }

  Status WritePng(const std::string& path) const {
    cairo_surface_flush(surface_);
    return WriteViaTempFile(path, [&](const std::string& tmp) -> Status {
      const cairo_status_t cs = cairo_surface_write_to_png(surface_, tmp.c_str());
      return cs == CAIRO_STATUS_SUCCESS ? Status::Ok() : IoError("cannot write " + path + ": " + cairo_status_to_string(cs));
    });
  }

 private:
  cairo_surface_t* surface_;
  cairo_t* cr_;
};

}  // namespace v2v
