// Plain definition structs of the [render] scene section: what to draw and
// how to map simulated time to video time. Filled by the scene parser (io),
// read by the renderer and the app.
#pragma once

#include <string>

#include "panflow/core/image.hpp"
#include "panflow/core/types.hpp"

namespace panflow::render {

// CutAway: the near half of the bed removed, see renderer.hpp.
enum class CameraPreset { Oblique, Top, Side, Free, CutAway };
enum class ColourMode {
  Uniform,
  Speed,
  Height,
  Tangential,
  Radial,
  Spin,
  TracerRadius,
  TracerHeight
};
enum class TimeMapping { RealTime, SlowMotion, TimeLapse, Stroboscopic };

struct CameraConfig {
  CameraPreset preset = CameraPreset::Oblique;
  // Free camera (lab frame, metres); presets compute their own from the pan size.
  Vec3 eye = Vec3(0.0, -0.45, 0.30);
  Vec3 target = Vec3(0.0, 0.0, 0.02);
  Vec3 up = Vec3::UnitZ();
  double fov_deg = 35;      // vertical field of view
  bool follow_pan = false;  // target follows the pan centre C(t)
};

// Pixels along each edge of the frame that the picture of the pan keeps
// clear of: the cameras fit the pan into the rest of the frame (the movie's
// text panel, colour bar and inset go into the margins).
struct FrameMargins {
  int left = 0, top = 0, right = 0, bottom = 0;
};

// render.overlay: the field drawn over the animation.
enum class Overlay { None, BottomArrows, Section };

struct RenderConfig {
  int width = 1280, height = 720;
  CameraConfig camera;
  ColourMode colour = ColourMode::Speed;
  // Colour-bar range; min == max means automatic (from the first frame).
  double colour_min = 0, colour_max = 0;
  std::string colour_map = "";  // "" = viridis for magnitudes, diverging for signed modes
  bool show_wall = true;        // translucent / cut-away side wall
  bool show_lid = false;
  bool show_guides = false;  // projection of the normal and the orbit of C
  // Movie frames: a curved arrow under the pan for the sense of its orbit
  // (model.md M1: counter-clockwise seen from above), labelled.
  bool show_rotation = true;
  // Height of the drawn side wall above the bottom [m]; 0 = automatic: the lid
  // height if the lid is drawn, else 1.5x the estimated bed depth + sigma
  // (clamped to [3 sigma, lid height]). The model's wall has no top; this is
  // only how much of it is drawn.
  double wall_height = 0;
  // MSAA samples of the GL frame (1, 2, 4, 8). Spheres, rims, guides and the
  // grid are antialiased analytically whatever this is; more samples only
  // smooth the remaining polygon edges (the glass wall's outline, the base
  // band) and cost about 2x per frame on llvmpipe at 4.
  int samples = 1;
  // Field overlay of the animation (model.md M5 fields, trailing window):
  // none, bottom-arrows (bottom-layer velocity arrows drawn in the 3D view
  // just above the bottom layer, hidden behind the layers above) or section
  // (the vertical section's velocity field as an inset beside the 3D view).
  Overlay overlay = Overlay::None;
  bool show_text = true;  // title, time, f, alpha, frame number, measures
  bool show_colour_bar = true;
  // Not a scene key: set by the movie from its frame layout.
  FrameMargins margins;
  // Not scene keys either. `read_back`: the pixel layout the frames will be
  // read back in (render()'s `layout`); the renderer keeps its colour buffer
  // in that byte order, so that reading a frame is a copy of its rows (the
  // other layout reads the same pixels, swapping red and blue on the way).
  PixelLayout read_back = PixelLayout::Rgba;
  // Read the rows back as on a driver without GL_MESA_pack_invert (bottom-up,
  // swapped afterwards), for the tests of that path.
  bool without_pack_invert = false;
  std::string title = "";  // "" = the scene's description (its name if it has none)
  // Video.
  double fps = 30;
  int crf = 21;  // H.264 quality, 0 (lossless) to 51
  TimeMapping time_mapping = TimeMapping::SlowMotion;
  double slow_motion = 10;      // simulated time runs this many times slower (SlowMotion)
  double time_lapse = 10;       // simulated time runs this many times faster (TimeLapse)
  double strobe_phase_deg = 0;  // pan phase of the stroboscopic frames
  // Movie window: from drive time `start` (after the M4 transient) for
  // `length` simulated seconds (0 = to the end); a run that ends before
  // `start` films its last `length` seconds instead.
  double start = 2;
  double length = 1;
  bool movie = true;   // write movie.mp4 in `panflow run`
  bool poster = true;  // write poster.png (the last frame) in `panflow run`
};

}  // namespace panflow::render
