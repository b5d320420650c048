/// @file
/// Headless rendering of rollout frames (OSMesa on llvmpipe, NOTES-deps.md): a side view of
/// the grasp every 0.1 s from 1 s before t_g to 1 s after, written as PPM images
/// (`frame_<ms>.ppm`, trajectory time in milliseconds); `tools/frames_to_png.py` turns them into
/// PNGs and a contact sheet of approach, touch and lift.
#pragma once

#include <memory>
#include <string>

#include "talon/sim/simulator.h"

namespace talon::sim {

/// When and how frames are taken: every period_s from from_s to to_s (trajectory or mission
/// time), the camera looking at @p body (its name in the model) from distance_m, elevation_deg
/// below the horizon, looking along +y (x to the right).
struct FrameWindow {
  double from_s = 0.0, to_s = 0.0, period_s = 0.1;
  std::string body = "object";
  double distance_m = 1.6, elevation_deg = -12.0;
  double lift_m = 0.25;  ///< the camera looks this far above the body [m]
};

/// Renders frames while a rollout runs (pass observe() as the StepObserver). One per thread.
class FrameRenderer {
 public:
  /// Frames go to @p directory (created); @p grasp_time_s centres the window (1 s either side,
  /// every 0.1 s, on the object).
  FrameRenderer(const Simulator& simulator, const std::string& directory, double grasp_time_s,
                int width = 640, int height = 480);
  /// Frames of @p window (a mission's flight: the platform, every 0.5 s).
  FrameRenderer(const std::string& directory, const FrameWindow& window, int width = 640,
                int height = 480);
  ~FrameRenderer();
  /// Renders a frame if @p t is on the 0.1 s grid inside the window.
  void observe(const mjModel_* model, const mjData_* data, double t);
  /// Number of frames written.
  int written() const { return written_; }

 private:
  struct Gl;
  std::unique_ptr<Gl> gl_;
  std::string directory_;
  FrameWindow window_;
  int width_, height_;
  int written_ = 0;
  long last_slot_ = -1000000;
};

}  // namespace talon::sim
