// The 3D renderer: a frame (positions at one instant) plus per-particle
// colours in, an RGBA image out. It sees the pan only through its kinematics
// (model.md M1) and never the engine. Everything is drawn into the
// renderer's own framebuffer object of a headless GL context (OSMesa today).
//
// Scene: a soft vertical gradient background; the pan at the frame's pose
// (bottom disk with a polar grid: rings every 2 sigma, spokes every 30
// degrees, a dot at C; a translucent glass side wall, stronger on the far
// half; rims drawn as lit tubes at the wall's foot and top and the base
// band's foot; the lid if RenderConfig::show_lid); spheres as point-sprite
// impostors (window-aligned squares of four vertices where a sprite would be
// dropped: a sphere at the frame's edge or too large) shaded per fragment
// (Blinn-Phong + hemisphere ambient), drawn back to front; guides on top if
// show_guides (the horizontal direction of the normal n drawn in the bottom
// plane as an arrow from C, pointing to the pan's low side; the orbit circle
// of C; a dot at C).
//
// Antialiasing is analytic, single-sampled unless config.samples > 1: sphere
// silhouettes (coverage from the distance to the silhouette, blended in
// painter's order), rim and guide lines (coverage from the pixel distance to
// the segment), grid lines. Each sphere takes its centre's depth over its
// whole square (no gl_FragDepth); see shaders/sphere.vert.glsl for why that
// orders it correctly against the pan.
//
// Cameras (CameraConfig):
//  - Oblique: perspective, fov 30 degrees, 35 degrees above the horizon,
//    azimuth 30 degrees right of -y; distance and target fitted so the pan
//    (wall and rims, over its whole orbit) fills ~90% of the tighter axis.
//  - Top: orthographic looking down -z (x right, y up in the image), the pan
//    rim (plus the orbit) filling 90% of the frame height. Orthographic so
//    that in-plane distances read the same everywhere and 2D overlays map
//    linearly.
//  - Side: perspective, fov 30 degrees, horizontal view along +y, fitted.
//  - CutAway: perspective, fov 30 degrees, 20 degrees above the horizon,
//    looking along +y at the vertical section through the pan's axis: the
//    near half of the bed is removed (cutPlane(): the plane through C and the
//    axis n facing the camera; spheres whose centres lie in front of it are
//    not drawn, the pan and the scene arrows are clipped at it), so the
//    section's face and the far half behind it show; fitted to the far half.
//  - Free: eye, target, up, fov_deg from the config.
//  - follow_pan: eye and target both translate with C(t) (a camera riding
//    with the pan's orbit, so the bed stays put and only the tilt moves; a
//    Free camera's eye and target are then relative to C).
//  - config.margins: every camera fits its picture into the frame less the
//    margins (pictureBounds()), as it would fit a frame of that size; the
//    margins show the background only (the picture is cut at their edges).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <vector>

#include "panflow/core/image.hpp"
#include "panflow/core/types.hpp"
#include "panflow/render/config.hpp"
#include "panflow/render/context.hpp"
#include "panflow/sim/frame.hpp"
#include "panflow/sim/kinematics.hpp"
#include "panflow/sim/params.hpp"

namespace panflow::render {

// The camera actually used (lab frame, metres) at one time.
struct CameraState {
  Vec3 eye = Vec3::Zero();
  Vec3 target = Vec3::Zero();
  Vec3 up = Vec3::UnitZ();
  double fov_deg = 30;  // vertical, perspective only
  bool orthographic = false;
  double ortho_half_height = 0;  // [m], orthographic only
  double near_plane = 0, far_plane = 0;
};

// An arrow drawn in the scene (lab frame, metres): white over a dark outline,
// its shaft 1.6 px wide, its head 40% of its projected length (at most 9 px).
// It is depth tested: it passes behind every sphere whose centre is nearer
// the eye than the arrow's point there (so arrows of the bottom layer, drawn
// a little above it, show over the bottom layer and not through the layers
// above it), and behind the pan's opaque parts.
struct SceneArrow {
  Vec3 tail, tip;
};

class Renderer {
 public:
  // Creates its own headless context unless one is given (a context may be
  // shared by several renderers; submit() and the read-back make it current).
  Renderer(const RenderConfig& config, const sim::SimConfig& sim,
           std::shared_ptr<GlContext> context = nullptr);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Renders the frame at frame.time. particle_colours: one per particle (the
  // alpha is ignored except that alpha 0 hides the particle), or empty for a
  // uniform grey-blue. Throws Error if the sizes differ. `arrows`: see SceneArrow.
  // `layout`: the image's byte order (Bgra: read back in the order a Cairo
  // canvas and the encoder take without a copy; cheapest in the layout of
  // config.read_back). `reuse`: an image whose pixel buffer the frame is read
  // into (all of it overwritten), e.g. one its consumer is done with: a
  // buffer of the frame's size saves allocating and zeroing one per frame.
  Image render(const sim::Frame& frame, const std::vector<Rgba>& particle_colours,
               const std::vector<SceneArrow>& arrows = {}, PixelLayout layout = PixelLayout::Rgba,
               Image reuse = {});

  // render() in three steps, so that a caller's work overlaps llvmpipe's
  // rasterization, which starts at submit() and runs on llvmpipe's threads
  // until readBackSubmitted() waits for it. prepare() is the frame's CPU side
  // (the hidden-sphere test, the depth sort, the vertex data; no GL) and may
  // run while the frame submitted before it is rasterized; it keeps no
  // reference to its arguments. submit() hands the prepared frame to GL;
  // readBackSubmitted() reads the frame submitted last (`layout`, `reuse`:
  // as render()'s). Called in the order
  // prepare, submit, read back (a prepare may come before the read-back of
  // the frame before); the same pixels as render(). Throws Error out of
  // order.
  void prepare(const sim::Frame& frame, const std::vector<Rgba>& particle_colours,
               const std::vector<SceneArrow>& arrows = {});
  void submit();
  Image readBackSubmitted(PixelLayout layout = PixelLayout::Rgba, Image reuse = {});
  // A frame is submitted and not read back yet.
  bool hasSubmitted() const { return submitted_time_.has_value(); }

  // Pixel coordinates (x right, y down, pixel centres at +0.5) of a lab point
  // at a frame time, as the renderer draws it.
  Eigen::Vector2d project(const Vec3& lab_point, double time) const;
  // Depth of a lab point along the view direction [m] (for overlay ordering).
  double viewDepth(const Vec3& lab_point, double time) const;
  Eigen::Matrix4d viewMatrix(double time) const;        // lab -> eye (GL: looking along -z)
  Eigen::Matrix4d projectionMatrix(double time) const;  // eye -> clip (GL conventions)
  CameraState camera(double time) const;
  // Radius in pixels of the silhouette of a sphere (exact on the view axis;
  // off axis the perspective silhouette is an ellipse stretched radially by
  // ~1/cos of the off-axis angle, i.e. < 2% inside the default framing).
  double projectedRadius(const Vec3& lab_centre, double radius, double time) const;

  // Pixel box (x right, y down, continuous pixel coordinates) that the pan
  // covers over a whole orbit: bottom, base band, rims and the drawn side wall
  // up to its top (the bed is inside it), sampled at 16 pan phases. Overlays
  // placed outside it never hide the pan or a particle below the wall's top,
  // whatever the frame. May reach outside the image (a free camera). The
  // cut-away's: the far half it draws.
  Eigen::AlignedBox2d panImageBounds() const;

  // The arrow for the pan's sense of rotation (model.md M1: orbit and tilt
  // both counter-clockwise seen from above, for f > 0): a horizontal arc of
  // 60 degrees about the pan axis, 1.06 times the pan's orbit envelope out,
  // at the height of the envelope's lowest point, centred on the side facing
  // the camera (for a camera looking straight down, the image's bottom side),
  // running in the sense of the orbit. Returned as pixel points from tail to
  // head (as project() gives them); empty for a static pan (f = 0).
  std::vector<Eigen::Vector2d> orbitArrowPath(double time) const;

  // The frame less config.margins (pixels, x right, y down, continuous
  // coordinates): where the cameras fit the pan.
  Eigen::AlignedBox2d pictureBounds() const;
  // The cut-away camera's cut at a time: (a, b, c, d) with a x + b y + c z + d
  // >= 0 [m] on the far side, the side drawn; empty for the other cameras.
  std::optional<Eigen::Vector4d> cutPlane(double time) const;

  // Background colour of image row y (top = 0).
  Rgba backgroundAt(int y) const;
  double particleRadius() const { return 0.5 * sim_.material.sigma; }
  double wallHeight() const { return wall_height_; }  // drawn side-wall height [m]
  const sim::PanKinematics& kinematics() const { return kinematics_; }
  const RenderConfig& config() const { return config_; }
  int width() const { return config_.width; }
  int height() const { return config_.height; }
  int samples() const {
    return samples_;
  }  // MSAA samples in use (config.samples, capped by the driver)
  const GlContext& context() const { return *context_; }
  // Spheres the frame prepared last draws: those that no pixel of the frame would
  // show (covered by nearer spheres, or outside the picture) are left out.
  std::size_t spheresDrawn() const { return spheres_drawn_; }

 private:
  struct Gl;         // GL objects (renderer.cpp)
  struct FrameView;  // one frame's camera, pan pose and matrices
  struct LineBatch;  // antialiased segments drawn in one call
  void buildPanMeshes();
  void setupCamera();
  double pictureAspect() const;

  // The passes of render(), in the order they draw.
  FrameView frameView(double time) const;
  void useSceneProgram(unsigned program, const FrameView& v) const;
  void drawBackground();
  void beginPicture(const FrameView& v);
  void scissorPicture();  // the scissor to the picture (inside the margins)
  void drawPanBottom(const FrameView& v);
  void prepareSpheres(const FrameView& v, const sim::Frame& frame,
                      const std::vector<Rgba>& particle_colours);
  void drawSpheres(const FrameView& v);
  void dropHiddenSpheres(const FrameView& v, const sim::Frame& frame);
  void scissorBottomOutsideSpheres(const FrameView& v);
  bool spritesFit(const FrameView& v, const sim::Frame& frame) const;
  void drawGlass(const FrameView& v);
  void drawRims(const FrameView& v);
  void prepareSceneArrows(const FrameView& v, const std::vector<SceneArrow>& arrows);
  void drawSceneArrows(const FrameView& v);
  void drawGuides(const FrameView& v);
  void drawLineBatch(const FrameView& v, const LineBatch& batch, bool world_width,
                     bool tube_shading, double depth_offset);
  void endPicture();
  Image readBack(double time, PixelLayout layout, Image image);

  RenderConfig config_;
  sim::SimConfig sim_;
  sim::PanKinematics kinematics_;
  std::shared_ptr<GlContext> context_;
  std::unique_ptr<Gl> gl_;
  CameraState base_camera_;  // at rest (before follow_pan's translation)
  double wall_height_ = 0;
  int samples_ = 1;
  std::size_t spheres_drawn_ = 0;
  std::unique_ptr<FrameView> prepared_;   // the view of the frame prepare() made ready
  bool has_prepared_ = false;             // a frame is prepared and not submitted yet
  std::optional<double> submitted_time_;  // the frame submitted and not read back yet
};

}  // namespace panflow::render
