// The ways lungstream-view shows the lung; each returns the exit code.
#pragma once

#include "view_options.h"

namespace lungstream::viewer {

// PNGs of each frame and eye into --out, optionally their masks and frames.csv.
int run_offscreen(const ViewOptions& options, const ViewSetup& setup);
// A desktop window (GLFW): drag to orbit, C colour mode, E eye, Q or Esc quits.
int run_window(const ViewOptions& options, const ViewSetup& setup);
// An OpenXR headset; exits 1 with one line where no runtime is installed.
int run_xr(const ViewOptions& options, const ViewSetup& setup);

}  // namespace lungstream::viewer
