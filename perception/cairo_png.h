// Writes a Cairo image surface to a PNG atomically (temp file + rename). Shared by the
// plot writers of this module; include only from Cairo-using .cc files.
#pragma once

#include <cairo.h>

#include <string>

#include "core/atomic_file.h"
#include "core/status.h"

namespace v2v::perception {

inline Status WriteSurfacePng(cairo_surface_t* surface, const std::string& path) {
  return WriteViaTempFile(path, [&](const std::string& tmp) -> Status {
    const cairo_status_t cs = cairo_surface_write_to_png(surface, tmp.c_str());
    return cs == CAIRO_STATUS_SUCCESS ? Status::Ok() : IoError("cannot write " + path + ": " + cairo_status_to_string(cs));
  });
}

}  // namespace v2v::perception
