#include "panflow/render/renderer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <string>

#include "gl_api.hpp"
#include "panflow/core/error.hpp"

namespace panflow::render {

namespace {

using Mat4 = Eigen::Matrix4d;
using Mat4f = Eigen::Matrix4f;

// Scene colours (sRGB): a light "slide" look.
const Vec3 kBackgroundTop(0.975, 0.980, 0.988);
const Vec3 kBackgroundBottom(0.855, 0.880, 0.910);
const Vec3 kBottomColour(0.880, 0.860, 0.820);
const Vec3 kBottomLines(0.640, 0.615, 0.575);
const Vec3 kRimColour(0.380, 0.400, 0.430);
const Vec3 kBaseColour(0.640, 0.650, 0.670);
const Vec3 kGlassColour(0.700, 0.790, 0.880);
const Vec3 kArrowColour(0.850, 0.250, 0.150);
const Vec3 kOrbitColour(0.150, 0.350, 0.800);
const Vec3 kSceneArrowColour(1.0, 1.0, 1.0), kSceneArrowOutline(0.08, 0.08, 0.08);
const Rgba kDefaultParticle{95, 125, 170, 255};
// View-space key light (from the upper left, in front of the picture).
const Eigen::Vector3f kLight = Eigen::Vector3f(-0.45f, 0.65f, 0.62f).normalized();
constexpr double kPresetFov = 30;         // degrees, Oblique, Side and CutAway
constexpr double kObliqueElevation = 35;  // degrees above the horizon
constexpr double kObliqueAzimuth = 30;    // degrees, from -y towards +x
constexpr double kCutAwayElevation = 20;  // degrees: the section face on, the bed behind it
constexpr double kFill = 0.90;            // fraction of the frame the pan fills
constexpr double kGlassInside = 0.30, kGlassOutside = 0.07, kLidGlass = 0.12;

Mat4 lookAt(const Vec3& eye, const Vec3& target, const Vec3& up_hint) {
  const Vec3 f = (target - eye).normalized();
  Vec3 s = f.cross(up_hint);
  if (s.norm() < 1e-9) s = f.cross(std::abs(f.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY());
  s.normalize();
  const Vec3 u = s.cross(f);
  Mat4 m = Mat4::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

Mat4 perspective(double fov_deg, double aspect, double near, double far) {
  const double t = 1.0 / std::tan(0.5 * degToRad(fov_deg));
  Mat4 m = Mat4::Zero();
  m(0, 0) = t / aspect;
  m(1, 1) = t;
  m(2, 2) = (far + near) / (near - far);
  m(2, 3) = 2 * far * near / (near - far);
  m(3, 2) = -1;
  return m;
}

Mat4 orthographic(double half_width, double half_height, double near, double far) {
  Mat4 m = Mat4::Identity();
  m(0, 0) = 1 / half_width;
  m(1, 1) = 1 / half_height;
  m(2, 2) = -2 / (far - near);
  m(2, 3) = -(far + near) / (far - near);
  return m;
}

Mat4 projectionOf(const CameraState& c, double aspect) {
  return c.orthographic ? orthographic(c.ortho_half_height * aspect, c.ortho_half_height,
                                       c.near_plane, c.far_plane)
                        : perspective(c.fov_deg, aspect, c.near_plane, c.far_plane);
}

void uploadMatrix(GLint location, const Mat4& m) {
  const Mat4f f = m.cast<float>();
  gl::UniformMatrix4fv(location, 1, GL_FALSE, f.data());  // Eigen is column-major, as GL
}

std::uint8_t toByte(double v) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255));
}

std::string hex(unsigned v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%x", v);
  return b;
}

// GL_MESA_pack_invert's pixel-store switch (not in glcorearb.h): glReadPixels
// writes the rows top-down.
constexpr GLenum kPackInvertMesa = 0x8758;

// Whether the current context lists `name` among its extensions.
bool hasExtension(const char* name) {
  GLint count = 0;
  gl::GetIntegerv(GL_NUM_EXTENSIONS, &count);
  for (GLint i = 0; i < count; ++i) {
    const GLubyte* s = gl::GetStringi(GL_EXTENSIONS, GLuint(i));
    if (s && std::strcmp(reinterpret_cast<const char*>(s), name) == 0) return true;
  }
  return false;
}

// Interleaved position + normal triangles, in pan coordinates.
struct MeshData {
  std::vector<float> v;
  void add(const Vec3& p, const Vec3& n) {
    v.insert(v.end(),
             {float(p.x()), float(p.y()), float(p.z()), float(n.x()), float(n.y()), float(n.z())});
  }
};

// A fan of 64 triangles: llvmpipe shades the 4x4 blocks along every edge of
// thin triangles more than once, and the rim line covers the polygon's edge
// (at most 0.0012 R inside the circle).
MeshData diskMesh(double radius, double z) {
  MeshData m;
  constexpr int kDiskSegments = 64;
  for (int i = 0; i < kDiskSegments; ++i) {
    const double a0 = 2 * kPi * i / kDiskSegments, a1 = 2 * kPi * (i + 1) / kDiskSegments;
    m.add(Vec3(0, 0, z), Vec3::UnitZ());
    m.add(Vec3(radius * std::cos(a0), radius * std::sin(a0), z), Vec3::UnitZ());
    m.add(Vec3(radius * std::cos(a1), radius * std::sin(a1), z), Vec3::UnitZ());
  }
  return m;
}

// Outward normals, counter-clockwise seen from outside.
MeshData cylinderMesh(double radius, double z0, double z1) {
  MeshData m;
  constexpr int kSegments = 128;
  for (int i = 0; i < kSegments; ++i) {
    const double a0 = 2 * kPi * i / kSegments, a1 = 2 * kPi * (i + 1) / kSegments;
    const Vec3 n0(std::cos(a0), std::sin(a0), 0), n1(std::cos(a1), std::sin(a1), 0);
    const Vec3 p00(radius * n0.x(), radius * n0.y(), z0), p10(radius * n1.x(), radius * n1.y(), z0);
    const Vec3 p11(radius * n1.x(), radius * n1.y(), z1), p01(radius * n0.x(), radius * n0.y(), z1);
    m.add(p00, n0), m.add(p10, n1), m.add(p11, n1);
    m.add(p00, n0), m.add(p11, n1), m.add(p01, n0);
  }
  return m;
}

// The vertical gradient behind everything: a full-screen triangle.
void drawBackgroundGradient(GLuint program, GLuint empty_vao, int height) {
  gl::UseProgram(program);
  for (auto [name, c] : {std::pair{"u_top", kBackgroundTop}, {"u_bottom", kBackgroundBottom}})
    gl::Uniform3f(gl::GetUniformLocation(program, name), float(c.x()), float(c.y()), float(c.z()));
  gl::Uniform1f(gl::GetUniformLocation(program, "u_height"), float(height));
  gl::BindVertexArray(empty_vao);
  gl::DrawArrays(GL_TRIANGLES, 0, 3);
}

struct Mesh {
  GLuint vao = 0, vbo = 0, ibo = 0;
  GLsizei count = 0;  // indices
};

// The triangles as indices into their distinct vertices (bit for bit equal
// position and normal): llvmpipe then runs the vertex shader once per shared
// vertex instead of once per corner, for the same vertex values.
Mesh uploadMesh(const MeshData& data) {
  Mesh m;
  std::vector<float> vertices;
  std::vector<std::uint32_t> indices;
  std::map<std::array<std::uint32_t, 6>, std::uint32_t> index_of;
  for (std::size_t k = 0; k + 6 <= data.v.size(); k += 6) {
    std::array<std::uint32_t, 6> bits;
    std::memcpy(bits.data(), &data.v[k], sizeof bits);
    const auto [it, added] = index_of.emplace(bits, std::uint32_t(vertices.size() / 6));
    if (added)
      vertices.insert(vertices.end(), data.v.begin() + std::ptrdiff_t(k),
                      data.v.begin() + std::ptrdiff_t(k + 6));
    indices.push_back(it->second);
  }
  gl::GenVertexArrays(1, &m.vao);
  gl::GenBuffers(1, &m.vbo);
  gl::GenBuffers(1, &m.ibo);
  gl::BindVertexArray(m.vao);
  gl::BindBuffer(GL_ARRAY_BUFFER, m.vbo);
  gl::BufferData(GL_ARRAY_BUFFER, GLsizeiptr(vertices.size() * sizeof(float)), vertices.data(),
                 GL_STATIC_DRAW);
  gl::BindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.ibo);
  gl::BufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(indices.size() * sizeof(std::uint32_t)),
                 indices.data(), GL_STATIC_DRAW);
  gl::EnableVertexAttribArray(0);
  gl::VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
  gl::EnableVertexAttribArray(1);
  gl::VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
                          reinterpret_cast<const void*>(3 * sizeof(float)));
  gl::BindVertexArray(0);
  m.count = GLsizei(indices.size());
  return m;
}

// Quads are four vertices carrying the same primitive plus a corner number,
// drawn as two indexed triangles: llvmpipe runs instanced draws as one
// pipeline pass per instance (~10 us each), which would dominate the frame.
struct SphereVertex {
  float x, y, z, r;
  std::uint8_t colour[4];  // rgb, corner
};
static_assert(sizeof(SphereVertex) == 20);

// Indices 0 1 2 2 1 3, 4 5 6 6 5 7, ... for `capacity` quads.
struct QuadIndices {
  GLuint ibo = 0;
  std::size_t capacity = 0;
};

struct LineVertex {
  float p0[4];  // lab xyz, half width
  float p1[4];
  std::uint8_t colour[4];
  float caps[3];  // round cap at the start, at the end; corner
};
static_assert(sizeof(LineVertex) == 48);

// One corner of a scene arrow's quad (arrow.vert.glsl).
struct ArrowVertex {
  float tail[4];  // lab xyz, neck as a fraction of the tip-to-tail line
  float tip[4];   // lab xyz, head length [pixels]
  float corner;
};
static_assert(sizeof(ArrowVertex) == 36);

double tubeRadius(const sim::SimConfig& sim) {
  return std::max(0.12 * sim.material.sigma, 0.006 * sim.pan.radius);
}
double baseThickness(const sim::SimConfig& sim) {
  return 0.5 * sim.material.sigma;
}

}  // namespace

// Line batches (one draw each; four vertices per segment).
struct Renderer::LineBatch {
  std::vector<LineVertex> lines;
  void segment(const Vec3& a, const Vec3& b, double hw0, double hw1, const Vec3& colour,
               double alpha, bool cap0 = true, bool cap1 = true) {
    LineVertex l{};
    for (int k = 0; k < 3; ++k) l.p0[k] = float(a[k]), l.p1[k] = float(b[k]);
    l.p0[3] = float(hw0), l.p1[3] = float(hw1);
    l.colour[0] = toByte(colour.x()), l.colour[1] = toByte(colour.y()),
    l.colour[2] = toByte(colour.z());
    l.colour[3] = toByte(alpha);
    l.caps[0] = cap0 ? 1.f : 0.f, l.caps[1] = cap1 ? 1.f : 0.f;
    for (int corner = 0; corner < 4; ++corner) {
      l.caps[2] = float(corner);
      lines.push_back(l);
    }
  }
  // A circle of `n` segments: centre + radius (cos a e1 + sin a e2).
  void circle(const Vec3& centre, const Vec3& e1, const Vec3& e2, double radius, double hw,
              const Vec3& colour, double alpha, int n = 128) {
    for (int k = 0; k < n; ++k) {
      const double a0 = 2 * kPi * k / n, a1 = 2 * kPi * (k + 1) / n;
      segment(centre + radius * (std::cos(a0) * e1 + std::sin(a0) * e2),
              centre + radius * (std::cos(a1) * e1 + std::sin(a1) * e2), hw, hw, colour, alpha);
    }
  }
};

struct Renderer::Gl {
  // A colour buffer: a renderbuffer or, for Bgra read-backs, a texture.
  struct Colour {
    GLuint renderbuffer = 0, texture = 0;
  };
  GLuint fbo = 0, depth_rb = 0;
  Colour colour;
  GLuint resolve_fbo = 0;  // samples > 1 only
  Colour resolve;
  GLuint background_fbo = 0;  // the gradient, drawn once; samples == 1 only
  Colour background;
  GLuint sphere_prog = 0, glass_prog = 0, mesh_prog = 0, bottom_prog = 0, background_prog = 0,
         line_prog = 0, arrow_prog = 0;
  GLuint empty_vao = 0;
  GLuint sphere_vao = 0, sphere_vbo = 0;
  GLuint line_vao = 0, line_vbo = 0;
  GLuint arrow_vao = 0, arrow_vbo = 0;
  QuadIndices quad_ibo;  // shared by the sphere, line and arrow vertex arrays
  Mesh disk, wall, base, lid;
  std::vector<SphereVertex> sphere_vertices;
  bool sphere_quads = false;  // sphere_vertices holds four corners per sphere
  std::vector<ArrowVertex> arrow_vertices;
  std::vector<std::uint64_t> keys;
  std::vector<std::uint8_t> opaque;  // pixels already opaque, nearest spheres first
  int opaque_x0 = 0, opaque_x1 = 0, opaque_y0 = 0, opaque_y1 = 0;  // the marked box, [x0, x1)
  std::vector<std::uint64_t> band_opaque;  // a band's rows of `opaque` ANDed, 8 pixels a word
  std::vector<std::array<int, 4>> bottom_scissors;  // x, y, width, height (GL rows); empty: all
  float max_point_size = 1;                         // GL_POINT_SIZE_RANGE's upper end [pixels]
  std::optional<bool> pack_invert;  // GL_MESA_pack_invert, asked on the first read-back
};

Renderer::Renderer(const RenderConfig& config, const sim::SimConfig& sim,
                   std::shared_ptr<GlContext> context)
    : config_(config),
      sim_(sim),
      kinematics_(sim.pan),
      context_(std::move(context)),
      gl_(std::make_unique<Gl>()) {
  if (config_.width < 16 || config_.height < 16 || config_.width > 16384 || config_.height > 16384)
    throw InputError("render size " + std::to_string(config_.width) + "x" +
                     std::to_string(config_.height) +
                     " is out of range (16 to 16384 pixels each way)");
  const FrameMargins& m = config_.margins;
  if (std::min({m.left, m.top, m.right, m.bottom}) < 0 || config_.width - m.left - m.right < 16 ||
      config_.height - m.top - m.bottom < 16)
    throw InputError("render margins (left " + std::to_string(m.left) + ", top " +
                     std::to_string(m.top) + ", right " + std::to_string(m.right) + ", bottom " +
                     std::to_string(m.bottom) + " px) leave less than 16 pixels of the " +
                     std::to_string(config_.width) + "x" + std::to_string(config_.height) +
                     " frame each way for the picture");
  if (!context_) context_ = createHeadlessContext();
  context_->makeCurrent();
  gl::load(*context_);

  // Drawn wall height.
  const double sigma = sim_.material.sigma, R = sim_.pan.radius;
  const double lid =
      sim_.pan.has_lid ? sim_.pan.lid_height : std::numeric_limits<double>::infinity();
  if (config_.wall_height > 0) {
    wall_height_ = config_.wall_height;
  } else if (config_.show_lid && sim_.pan.has_lid) {
    wall_height_ = sim_.pan.lid_height;
  } else {
    // Bed depth at a loose packing (volume fraction 0.55).
    const double bed =
        double(sim_.particles) * (kPi / 6) * sigma * sigma * sigma / (0.55 * kPi * R * R);
    wall_height_ = std::min(std::max(1.5 * bed + sigma, 3 * sigma), lid);
  }

  // The framebuffer everything is drawn into. Single-sampled by default:
  // every edge that matters has an analytic coverage, which costs a fraction
  // of 4x MSAA on llvmpipe. With samples > 1 it is multisampled and resolved
  // into a single-sampled one for the read-back.
  Gl& g = *gl_;
  const int w = config_.width, h = config_.height;
  GLint max_samples = 1;
  gl::GetIntegerv(GL_MAX_SAMPLES, &max_samples);
  samples_ = std::clamp(config_.samples, 1, std::max(1, int(max_samples)));
  auto makeRb = [&](GLenum format, int samples) {
    GLuint rb = 0;
    gl::GenRenderbuffers(1, &rb);
    gl::BindRenderbuffer(GL_RENDERBUFFER, rb);
    gl::RenderbufferStorageMultisample(GL_RENDERBUFFER, samples > 1 ? samples : 0, format, w, h);
    return rb;
  };
  // A colour buffer of 8 bits a channel. Read back as Bgra, a single-sampled
  // one is a texture of the unsized GL_RGBA given GL_BGRA bytes: Mesa then
  // stores it as B8G8R8A8 (the format those bytes copy into; GL_RGBA8, as a
  // renderbuffer or a texture, is R8G8B8A8 whatever the bytes), so that
  // glReadPixels(GL_BGRA) copies rows instead of swapping red and blue in
  // every pixel, and a blit from another such buffer is a copy too. The
  // fragments are the same: blending and the conversion to bytes work on
  // the channels, whatever their order in memory (docs/benchmarks.md).
  auto makeColour = [&](int samples) {
    Gl::Colour c;
    if (samples > 1 || config_.read_back != PixelLayout::Bgra) {
      c.renderbuffer = makeRb(GL_RGBA8, samples);
      return c;
    }
    gl::GenTextures(1, &c.texture);
    gl::BindTexture(GL_TEXTURE_2D, c.texture);
    gl::TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl::TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gl::TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, w, h, 0, GL_BGRA, GL_UNSIGNED_BYTE, nullptr);
    gl::BindTexture(GL_TEXTURE_2D, 0);
    return c;
  };
  // A framebuffer (left bound) with `colour` and, if nonzero, `depth` attached.
  auto makeFbo = [&](const Gl::Colour& colour, GLuint depth, const char* what) {
    GLuint fbo = 0;
    gl::GenFramebuffers(1, &fbo);
    gl::BindFramebuffer(GL_FRAMEBUFFER, fbo);
    if (colour.texture != 0)
      gl::FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, colour.texture,
                               0);
    else
      gl::FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                                  colour.renderbuffer);
    if (depth != 0)
      gl::FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
    const GLenum status = gl::CheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE)
      throw Error(std::string("OpenGL ") + what + " framebuffer " + std::to_string(w) + "x" +
                  std::to_string(h) + " is incomplete (status " + hex(status) + ")");
    return fbo;
  };
  g.colour = makeColour(samples_);
  g.depth_rb = makeRb(GL_DEPTH_COMPONENT24, samples_);
  g.fbo = makeFbo(g.colour, g.depth_rb, "draw");
  if (samples_ > 1) {
    g.resolve = makeColour(1);
    g.resolve_fbo = makeFbo(g.resolve, 0, "resolve");
  }

  g.sphere_prog = linkProgram("sphere.vert.glsl", "sphere.frag.glsl");
  GLfloat point_sizes[2] = {1, 1};
  gl::GetFloatv(GL_POINT_SIZE_RANGE, point_sizes);
  g.max_point_size = point_sizes[1];
  g.mesh_prog = linkProgram("mesh.vert.glsl", "mesh.frag.glsl");
  g.bottom_prog = linkProgram("bottom.vert.glsl", "bottom.frag.glsl");
  g.background_prog = linkProgram("background.vert.glsl", "background.frag.glsl");
  g.glass_prog = linkProgram("glass.vert.glsl", "glass.frag.glsl");
  g.line_prog = linkProgram("line.vert.glsl", "line.frag.glsl");
  g.arrow_prog = linkProgram("arrow.vert.glsl", "arrow.frag.glsl");

  gl::GenVertexArrays(1, &g.empty_vao);
  gl::GenBuffers(1, &g.quad_ibo.ibo);
  // One vertex array per vertex layout, each over its own buffer and the
  // shared quad indices; attribute k is `size` components at `offset`.
  auto makeVertexArray = [&g](GLuint& vao, GLuint& vbo) {
    gl::GenVertexArrays(1, &vao);
    gl::GenBuffers(1, &vbo);
    gl::BindVertexArray(vao);
    gl::BindBuffer(GL_ARRAY_BUFFER, vbo);
    gl::BindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.quad_ibo.ibo);
  };
  auto attribute = [](GLuint k, GLint size, GLenum type, std::size_t stride, std::size_t offset) {
    gl::EnableVertexAttribArray(k);
    gl::VertexAttribPointer(k, size, type, type == GL_UNSIGNED_BYTE ? GL_TRUE : GL_FALSE,
                            GLsizei(stride), reinterpret_cast<const void*>(offset));
  };
  makeVertexArray(g.sphere_vao, g.sphere_vbo);
  attribute(0, 4, GL_FLOAT, sizeof(SphereVertex), 0);
  attribute(1, 4, GL_UNSIGNED_BYTE, sizeof(SphereVertex), offsetof(SphereVertex, colour));

  makeVertexArray(g.line_vao, g.line_vbo);
  attribute(0, 4, GL_FLOAT, sizeof(LineVertex), 0);
  attribute(1, 4, GL_FLOAT, sizeof(LineVertex), offsetof(LineVertex, p1));
  attribute(2, 4, GL_UNSIGNED_BYTE, sizeof(LineVertex), offsetof(LineVertex, colour));
  attribute(3, 3, GL_FLOAT, sizeof(LineVertex), offsetof(LineVertex, caps));

  makeVertexArray(g.arrow_vao, g.arrow_vbo);
  attribute(0, 4, GL_FLOAT, sizeof(ArrowVertex), 0);
  attribute(1, 4, GL_FLOAT, sizeof(ArrowVertex), offsetof(ArrowVertex, tip));
  attribute(2, 1, GL_FLOAT, sizeof(ArrowVertex), offsetof(ArrowVertex, corner));
  gl::BindVertexArray(0);

  // The background gradient does not change from frame to frame: drawn once
  // here, each frame copies it. Shading the full-screen triangle took about
  // 12 % of a frame's instructions on llvmpipe (41 M of 342 M, N = 2175 at
  // 1280x720); a blit between framebuffers of the same size and format is a
  // memory copy there (about 1 M). Same pixels: the same shader drew them.
  if (samples_ == 1) {
    g.background = makeColour(1);
    g.background_fbo = makeFbo(g.background, 0, "background");
    gl::Viewport(0, 0, w, h);
    gl::Disable(GL_DEPTH_TEST);
    gl::Disable(GL_BLEND);
    gl::Disable(GL_DITHER);
    gl::ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    drawBackgroundGradient(g.background_prog, g.empty_vao, h);
  }

  buildPanMeshes();
  setupCamera();
  const GLenum err = gl::GetError();
  if (err != GL_NO_ERROR)
    throw Error("OpenGL error " + hex(err) + " while setting up the renderer");
}

Renderer::~Renderer() {
  if (!gl_ || !context_) return;
  try {
    context_->makeCurrent();
  } catch (...) {
    return;
  }
  Gl& g = *gl_;
  for (GLuint p : {g.sphere_prog, g.glass_prog, g.mesh_prog, g.bottom_prog, g.background_prog,
                   g.line_prog, g.arrow_prog})
    if (p) gl::DeleteProgram(p);
  for (Mesh* m : {&g.disk, &g.wall, &g.base, &g.lid}) {
    if (m->vbo) gl::DeleteBuffers(1, &m->vbo);
    if (m->ibo) gl::DeleteBuffers(1, &m->ibo);
    if (m->vao) gl::DeleteVertexArrays(1, &m->vao);
  }
  for (GLuint b : {g.sphere_vbo, g.line_vbo, g.arrow_vbo, g.quad_ibo.ibo})
    if (b) gl::DeleteBuffers(1, &b);
  for (GLuint a : {g.empty_vao, g.sphere_vao, g.line_vao, g.arrow_vao})
    if (a) gl::DeleteVertexArrays(1, &a);
  for (GLuint f : {g.fbo, g.resolve_fbo, g.background_fbo})
    if (f) gl::DeleteFramebuffers(1, &f);
  for (const Gl::Colour* c : {&g.colour, &g.resolve, &g.background}) {
    if (c->renderbuffer) gl::DeleteRenderbuffers(1, &c->renderbuffer);
    if (c->texture) gl::DeleteTextures(1, &c->texture);
  }
  if (g.depth_rb) gl::DeleteRenderbuffers(1, &g.depth_rb);
}

void Renderer::buildPanMeshes() {
  const double R = sim_.pan.radius;
  Gl& g = *gl_;
  g.disk = uploadMesh(diskMesh(R, 0));
  g.wall = uploadMesh(cylinderMesh(R, 0, wall_height_));
  g.base = uploadMesh(cylinderMesh(R, -baseThickness(sim_), 0));
  if (sim_.pan.has_lid) g.lid = uploadMesh(diskMesh(R, sim_.pan.lid_height));
}

void Renderer::setupCamera() {
  const double R = sim_.pan.radius, A = sim_.pan.orbit_radius, tube = tubeRadius(sim_);
  const double sigma = sim_.material.sigma;
  const double slope = R * std::sin(std::abs(sim_.pan.tilt));
  const double top =
      std::max(wall_height_, config_.show_lid && sim_.pan.has_lid ? sim_.pan.lid_height : 0.0);
  const double rho = R + A + tube;  // lab-frame radius the pan reaches
  const double z_low = -baseThickness(sim_) - slope - tube, z_high = top + slope + tube;
  const double aspect = pictureAspect();
  const Vec3 centre(0, 0, 0.5 * (z_low + z_high));
  const double bound = std::hypot(rho, 0.5 * (z_high - z_low));
  // Depth range: the pan's bounding sphere, widened for particles thrown
  // above the rim.
  const double reach = 1.6 * bound + 4 * sigma;

  // The pan's lab-frame envelope over its orbit; the cut-away keeps the far
  // half of it (the cut passes through C, which orbits A_c about the axis).
  const bool cut_away = config_.camera.preset == CameraPreset::CutAway;
  std::vector<Vec3> points;
  for (double z : {z_low, z_high})
    for (int k = 0; k < 90; ++k) {
      const double a = 2 * kPi * k / 90;
      const double y = rho * std::sin(a);
      points.emplace_back(rho * std::cos(a), cut_away ? std::max(y, -(A + tube)) : y, z);
    }

  CameraState c;
  const CameraConfig& cc = config_.camera;
  auto depthRange = [&](CameraState& cam) {
    const double dist = (cam.eye - centre).norm();
    cam.near_plane = std::max(dist - reach, 0.005 * bound);
    cam.far_plane = dist + reach;
  };
  if (cc.preset == CameraPreset::Top) {
    c.orthographic = true;
    c.target = Vec3(0, 0, 0);
    c.eye = Vec3(0, 0, z_high + 2 * bound);
    c.up = Vec3::UnitY();
    c.ortho_half_height = std::max(rho / kFill, rho / (kFill * aspect));
    c.fov_deg = 0;
    depthRange(c);
  } else if (cc.preset == CameraPreset::Free) {
    if (!(cc.fov_deg > 0 && cc.fov_deg < 180))
      throw InputError("camera fov_deg " + std::to_string(cc.fov_deg) +
                       " is out of range (0 to 180 degrees)");
    if ((cc.eye - cc.target).norm() <= 0) throw InputError("camera eye and target coincide");
    c.eye = cc.eye;
    c.target = cc.target;
    c.up = cc.up;
    c.fov_deg = cc.fov_deg;
    depthRange(c);
  } else {
    Vec3 dir;  // from the target to the eye
    if (cc.preset == CameraPreset::Oblique) {
      const double el = degToRad(kObliqueElevation), az = degToRad(kObliqueAzimuth);
      dir = Vec3(std::sin(az) * std::cos(el), -std::cos(az) * std::cos(el), std::sin(el));
    } else if (cut_away) {
      const double el = degToRad(kCutAwayElevation);
      dir = Vec3(0, -std::cos(el), std::sin(el));
    } else {
      dir = Vec3(0, -1, 0);
    }
    c.up = Vec3::UnitZ();
    c.fov_deg = kPresetFov;
    c.target = centre;
    const double tan_half = std::tan(0.5 * degToRad(c.fov_deg));
    // Distance so that every envelope point is inside kFill of the frame,
    // then re-centre the target on the projected extent; a few rounds.
    for (int round = 0; round < 4; ++round) {
      auto extent = [&](double d, Eigen::Vector4d* box) {
        const Mat4 view = lookAt(c.target + d * dir, c.target, c.up);
        const Mat4 proj = perspective(c.fov_deg, aspect, 1e-4 * d, 10 * d);
        double m = 0;
        Eigen::Vector4d b(1e9, -1e9, 1e9, -1e9);
        for (const Vec3& p : points) {
          const Eigen::Vector4d q = proj * view * p.homogeneous();
          if (q.w() <= 0) return 1e9;
          const double x = q.x() / q.w(), y = q.y() / q.w();
          b = Eigen::Vector4d(std::min(b[0], x), std::max(b[1], x), std::min(b[2], y),
                              std::max(b[3], y));
          m = std::max({m, std::abs(x), std::abs(y)});
        }
        if (box) *box = b;
        return m;
      };
      double lo = 1.01 * bound, hi = 100 * bound;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (extent(mid, nullptr) > kFill ? lo : hi) = mid;
      }
      Eigen::Vector4d box;
      extent(hi, &box);
      const Mat4 view = lookAt(c.target + hi * dir, c.target, c.up);
      const Vec3 right = view.block<1, 3>(0, 0).transpose(),
                 up = view.block<1, 3>(1, 0).transpose();
      const double cx = 0.5 * (box[0] + box[1]), cy = 0.5 * (box[2] + box[3]);
      c.target += cx * hi * tan_half * aspect * right + cy * hi * tan_half * up;
      c.eye = c.target + hi * dir;
    }
    depthRange(c);
  }
  base_camera_ = c;
}

CameraState Renderer::camera(double time) const {
  CameraState c = base_camera_;
  if (config_.camera.follow_pan) {
    const Vec3 shift = kinematics_.pose(time).centre;
    c.eye += shift;
    c.target += shift;
  }
  return c;
}

Eigen::Matrix4d Renderer::viewMatrix(double time) const {
  const CameraState c = camera(time);
  return lookAt(c.eye, c.target, c.up);
}

double Renderer::pictureAspect() const {
  const FrameMargins& m = config_.margins;
  return double(config_.width - m.left - m.right) / (config_.height - m.top - m.bottom);
}

Eigen::AlignedBox2d Renderer::pictureBounds() const {
  const FrameMargins& m = config_.margins;
  return Eigen::AlignedBox2d(Eigen::Vector2d(m.left, m.top),
                             Eigen::Vector2d(config_.width - m.right, config_.height - m.bottom));
}

Eigen::Matrix4d Renderer::projectionMatrix(double time) const {
  // The camera's projection fills the picture; this maps it into the frame.
  const FrameMargins& m = config_.margins;
  const double w = config_.width, h = config_.height;
  Mat4 to_frame = Mat4::Identity();
  to_frame(0, 0) = (w - m.left - m.right) / w;
  to_frame(1, 1) = (h - m.top - m.bottom) / h;
  to_frame(0, 3) = double(m.left - m.right) / w;
  to_frame(1, 3) = double(m.bottom - m.top) / h;
  return to_frame * projectionOf(camera(time), pictureAspect());
}

std::optional<Eigen::Vector4d> Renderer::cutPlane(double time) const {
  if (config_.camera.preset != CameraPreset::CutAway) return std::nullopt;
  const sim::PanPose pose = kinematics_.pose(time);
  const CameraState c = camera(time);
  // Towards the eye, across the pan's axis n.
  Vec3 towards = c.eye - c.target;
  towards -= towards.dot(pose.normal) * pose.normal;
  towards.normalize();
  Eigen::Vector4d plane;
  plane << -towards, towards.dot(pose.centre);
  return plane;
}

Eigen::Vector2d Renderer::project(const Vec3& lab_point, double time) const {
  const Eigen::Vector4d q = projectionMatrix(time) * viewMatrix(time) * lab_point.homogeneous();
  return Eigen::Vector2d((q.x() / q.w() + 1) * 0.5 * config_.width,
                         (1 - q.y() / q.w()) * 0.5 * config_.height);
}

double Renderer::viewDepth(const Vec3& lab_point, double time) const {
  return -(viewMatrix(time) * lab_point.homogeneous()).z();
}

double Renderer::projectedRadius(const Vec3& lab_centre, double radius, double time) const {
  const CameraState c = camera(time);
  const double half_h = 0.5 * (config_.height - config_.margins.top - config_.margins.bottom);
  if (c.orthographic) return radius * half_h / c.ortho_half_height;
  const double d = (lab_centre - c.eye).norm();
  if (d <= radius) return std::numeric_limits<double>::infinity();
  const double tan_theta = radius / std::sqrt(d * d - radius * radius);
  return half_h / std::tan(0.5 * degToRad(c.fov_deg)) * tan_theta;
}

Eigen::AlignedBox2d Renderer::panImageBounds() const {
  const double R = sim_.pan.radius + tubeRadius(sim_);
  const double period = kinematics_.period();
  const double t0 = sim_.pan.drive_start;
  Eigen::AlignedBox2d box;
  constexpr int kPhases = 16, kAngles = 96;
  for (int k = 0; k < kPhases; ++k) {
    const double t = std::isfinite(period) ? t0 + period * k / kPhases : t0;
    const sim::PanPose pose = kinematics_.pose(t);
    // The cut-away draws the far half only: from the rim's crossing of the
    // cut (an azimuth phi0 in pan coordinates) half a turn round.
    const std::optional<Eigen::Vector4d> cut = cutPlane(t);
    double from = 0, span = 2 * kPi;
    if (cut) {
      const Vec3 m = kinematics_.orientation(pose).transpose() * cut->head<3>();
      from = std::atan2(m.y(), m.x()) - 0.5 * kPi, span = kPi;
    }
    for (double z : {-baseThickness(sim_) - tubeRadius(sim_), wall_height_ + tubeRadius(sim_)})
      for (int a = 0; a <= kAngles; ++a) {
        const double phi = from + span * a / kAngles;
        const Vec3 p = kinematics_.toLab(pose, Vec3(R * std::cos(phi), R * std::sin(phi), z));
        box.extend(project(p, t));
      }
    if (!std::isfinite(period)) break;
  }
  return box;
}

std::vector<Eigen::Vector2d> Renderer::orbitArrowPath(double time) const {
  std::vector<Eigen::Vector2d> path;
  const double omega = kinematics_.omega();
  if (!(std::abs(omega) > 0)) return path;
  const double R = sim_.pan.radius, A = sim_.pan.orbit_radius, tube = tubeRadius(sim_);
  const double rho = 1.06 * (R + A + tube);
  const double z = -baseThickness(sim_) - R * std::sin(std::abs(sim_.pan.tilt)) - tube;
  const CameraState c = camera(time);
  Vec3 towards = c.eye - c.target;
  towards.z() = 0;
  if (towards.norm() < 1e-6 * (c.eye - c.target).norm()) towards = Vec3(-c.up.x(), -c.up.y(), 0);
  if (towards.norm() == 0) towards = Vec3(0, -1, 0);
  const double centre = std::atan2(towards.y(), towards.x());
  const double sense = omega > 0 ? 1.0 : -1.0;  // counter-clockwise for omega > 0
  const Vec3 shift = config_.camera.follow_pan ? Vec3(kinematics_.pose(time).centre.x(),
                                                      kinematics_.pose(time).centre.y(), 0)
                                               : Vec3::Zero();
  constexpr int kPoints = 25;
  const double half_span = degToRad(30);
  for (int k = 0; k < kPoints; ++k) {
    const double a = centre + sense * half_span * (2.0 * k / (kPoints - 1) - 1);
    path.push_back(project(shift + Vec3(rho * std::cos(a), rho * std::sin(a), z), time));
  }
  return path;
}

Rgba Renderer::backgroundAt(int y) const {
  const double t = (config_.height - y - 0.5) / config_.height;
  const Vec3 c = kBackgroundBottom + t * (kBackgroundTop - kBackgroundBottom);
  return {toByte(c.x()), toByte(c.y()), toByte(c.z()), 255};
}

// What every pass of one frame draws with: the camera, the pan's pose and the
// matrices, computed once per frame.
struct Renderer::FrameView {
  double time = 0;
  CameraState camera;
  Mat4 view, proj, model;
  sim::PanPose pose;
  Eigen::Matrix3d orientation;  // Q: pan -> lab
  Eigen::Vector3f up_view;      // lab +z in view space
  // Pixel size: per unit distance (perspective) or in metres (orthographic).
  double pixel = 0;
  // Cut-away: the near half goes (spheres by their centres, the pan and the
  // arrows clipped by GL at the plane).
  std::optional<Eigen::Vector4d> cut;
};

namespace {

GLint uniformOf(GLuint program, const char* name) {
  return gl::GetUniformLocation(program, name);
}

void drawMesh(const Mesh& m) {
  if (!m.count) return;
  gl::BindVertexArray(m.vao);
  gl::DrawElements(GL_TRIANGLES, m.count, GL_UNSIGNED_INT, nullptr);
}

// Binds the quad index buffer to the current vertex array, grown to at least
// `quads` quads.
void bindQuadIndices(QuadIndices& b, std::size_t quads) {
  gl::BindBuffer(GL_ELEMENT_ARRAY_BUFFER, b.ibo);
  if (quads <= b.capacity) return;
  const std::size_t capacity = std::max<std::size_t>(quads, 2 * b.capacity);
  if (4 * capacity > std::numeric_limits<std::uint32_t>::max())
    throw Error("render: too many quads");
  std::vector<std::uint32_t> idx;
  idx.reserve(6 * capacity);
  for (std::size_t q = 0; q < capacity; ++q) {
    const auto v = std::uint32_t(4 * q);
    idx.insert(idx.end(), {v, v + 1, v + 2, v + 2, v + 1, v + 3});
  }
  gl::BufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(idx.size() * sizeof(std::uint32_t)),
                 idx.data(), GL_STATIC_DRAW);
  b.capacity = capacity;
}

}  // namespace

Renderer::FrameView Renderer::frameView(double time) const {
  FrameView v;
  v.time = time;
  v.camera = camera(time);
  const CameraState& cam = v.camera;
  v.view = lookAt(cam.eye, cam.target, cam.up);
  v.proj = projectionMatrix(time);
  v.pose = kinematics_.pose(time);
  v.orientation = kinematics_.orientation(v.pose);
  v.model = Mat4::Identity();
  v.model.block<3, 3>(0, 0) = v.orientation;
  v.model.block<3, 1>(0, 3) = v.pose.centre;
  v.up_view = (v.view.block<3, 3>(0, 0) * Vec3::UnitZ()).cast<float>();
  const double picture_h = config_.height - config_.margins.top - config_.margins.bottom;
  v.pixel = cam.orthographic ? 2 * cam.ortho_half_height / picture_h
                             : 2 * std::tan(0.5 * degToRad(cam.fov_deg)) / picture_h;
  v.cut = cutPlane(time);
  return v;
}

// Makes `program` current with the uniforms every scene program shares (those
// a program lacks are skipped by GL: location -1).
void Renderer::useSceneProgram(unsigned program, const FrameView& v) const {
  gl::UseProgram(program);
  uploadMatrix(uniformOf(program, "u_view"), v.view);
  uploadMatrix(uniformOf(program, "u_proj"), v.proj);
  const GLint m = uniformOf(program, "u_model");
  if (m >= 0) uploadMatrix(m, v.model);
  gl::Uniform1i(uniformOf(program, "u_ortho"), v.camera.orthographic ? 1 : 0);
  gl::Uniform3f(uniformOf(program, "u_light"), kLight.x(), kLight.y(), kLight.z());
  gl::Uniform3f(uniformOf(program, "u_up_view"), v.up_view.x(), v.up_view.y(), v.up_view.z());
  const GLint c = uniformOf(program, "u_clip");
  if (c >= 0) {
    Eigen::Vector4f clip = Eigen::Vector4f::Zero();
    if (v.cut) clip = v.cut->cast<float>();
    gl::Uniform4f(c, clip[0], clip[1], clip[2], clip[3]);
  }
}

void Renderer::prepare(const sim::Frame& frame, const std::vector<Rgba>& particle_colours,
                       const std::vector<SceneArrow>& arrows) {
  const std::size_t n = frame.position.size();
  if (!particle_colours.empty() && particle_colours.size() != n)
    throw Error("render: " + std::to_string(particle_colours.size()) + " particle colours for " +
                std::to_string(n) + " particles");
  if (n >= (std::size_t(1) << 30)) throw Error("render: too many particles");
  if (!prepared_) prepared_ = std::make_unique<FrameView>();
  *prepared_ = frameView(frame.time);
  prepareSpheres(*prepared_, frame, particle_colours);
  scissorBottomOutsideSpheres(*prepared_);
  prepareSceneArrows(*prepared_, arrows);
  has_prepared_ = true;
}

void Renderer::submit() {
  if (!has_prepared_) throw Error("render: no prepared frame to submit");
  if (submitted_time_) throw Error("render: the frame submitted before is not read back");
  has_prepared_ = false;
  context_->makeCurrent();
  const FrameView& v = *prepared_;
  drawBackground();
  beginPicture(v);
  drawPanBottom(v);
  drawSpheres(v);
  drawGlass(v);
  drawRims(v);
  drawSceneArrows(v);
  drawGuides(v);
  endPicture();
  // llvmpipe rasterizes the frame from here on its own threads, while this
  // thread goes on (the read-back waits for it).
  gl::Flush();
  submitted_time_ = v.time;
}

Image Renderer::readBackSubmitted(PixelLayout layout, Image reuse) {
  if (!submitted_time_) throw Error("render: no submitted frame to read back");
  const double time = *submitted_time_;
  submitted_time_.reset();
  context_->makeCurrent();
  gl::BindFramebuffer(GL_FRAMEBUFFER, gl_->fbo);  // another renderer may share the context
  return readBack(time, layout, std::move(reuse));
}

Image Renderer::render(const sim::Frame& frame, const std::vector<Rgba>& particle_colours,
                       const std::vector<SceneArrow>& arrows, PixelLayout layout, Image reuse) {
  prepare(frame, particle_colours, arrows);
  submit();
  return readBackSubmitted(layout, std::move(reuse));
}

// The vertical gradient over the whole frame (alpha 1 everywhere; the passes
// after it leave alpha alone), copied from the one drawn at construction
// (multisampled: drawn), and a cleared depth buffer.
void Renderer::drawBackground() {
  Gl& g = *gl_;
  const int w = config_.width, h = config_.height;
  gl::BindFramebuffer(GL_FRAMEBUFFER, g.fbo);
  gl::Viewport(0, 0, w, h);
  gl::Disable(GL_DITHER);
  gl::Disable(GL_BLEND);
  gl::Disable(GL_CULL_FACE);
  gl::ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  gl::DepthMask(GL_TRUE);
  gl::ClearDepth(1.0);
  gl::Clear(GL_DEPTH_BUFFER_BIT);
  gl::Disable(GL_DEPTH_TEST);
  if (g.background_fbo) {
    gl::BindFramebuffer(GL_READ_FRAMEBUFFER, g.background_fbo);
    gl::BlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    gl::BindFramebuffer(GL_FRAMEBUFFER, g.fbo);
  } else {
    drawBackgroundGradient(g.background_prog, g.empty_vao, h);
  }
}

// The state the scene passes share: alpha masked, depth tested, the cut-away's
// clip plane, and the scissor that keeps the margins background only (GL rows
// are bottom-up).
void Renderer::beginPicture(const FrameView& v) {
  gl::ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_FALSE);
  gl::Enable(GL_DEPTH_TEST);
  gl::DepthFunc(GL_LESS);
  if (v.cut) gl::Enable(GL_CLIP_DISTANCE0);
  gl::Enable(GL_SCISSOR_TEST);
  scissorPicture();
}

void Renderer::scissorPicture() {
  const FrameMargins& margins = config_.margins;
  gl::Scissor(margins.left, margins.bottom, config_.width - margins.left - margins.right,
              config_.height - margins.top - margins.bottom);
}

// The opaque pan: the bottom with its polar grid, the base band under it.
void Renderer::drawPanBottom(const FrameView& v) {
  Gl& g = *gl_;
  useSceneProgram(g.bottom_prog, v);
  // The flat bottom's lighting (one value for the whole disk, in float as the
  // shaders compute): a hemisphere ambient and the key light; seen from below,
  // a plain grey.
  const Eigen::Vector3f normal =
      (v.view.block<3, 3>(0, 0) * v.pose.normal).cast<float>().normalized();
  const bool from_below = v.camera.orthographic
                              ? normal.z() < 0
                              : v.pose.normal.dot(v.camera.eye) < kinematics_.bottomOffset();
  const Eigen::Vector3f n = from_below ? Eigen::Vector3f(-normal) : normal;
  const float ndl = std::max(n.dot(kLight), 0.f), hemi = 0.5f + 0.5f * n.dot(v.up_view);
  const Eigen::Vector3f ambient =
      Eigen::Vector3f(0.35f, 0.34f, 0.33f) +
      hemi * (Eigen::Vector3f(0.62f, 0.63f, 0.65f) - Eigen::Vector3f(0.35f, 0.34f, 0.33f));
  const Eigen::Vector3f light = (ambient.array() + 0.45f * ndl).sqrt();
  auto setLit = [&](const char* name, const Vec3& srgb) {
    const Eigen::Vector3f c = srgb.cast<float>().cwiseProduct(light);
    gl::Uniform3f(uniformOf(g.bottom_prog, name), c.x(), c.y(), c.z());
  };
  const Vec3 below(0.55, 0.55, 0.56);
  setLit("u_lit_colour", from_below ? below : kBottomColour);
  setLit("u_lit_line_colour", from_below ? below : kBottomLines);
  gl::Uniform1f(uniformOf(g.bottom_prog, "u_sigma"), float(sim_.material.sigma));
  if (g.bottom_scissors.empty()) {
    drawMesh(g.disk);
  } else {
    for (const std::array<int, 4>& r : g.bottom_scissors) {
      gl::Scissor(r[0], r[1], r[2], r[3]);
      drawMesh(g.disk);
    }
    scissorPicture();
  }
  useSceneProgram(g.mesh_prog, v);
  gl::Uniform1i(uniformOf(g.mesh_prog, "u_glass"), 0);
  gl::Uniform4f(uniformOf(g.mesh_prog, "u_colour"), float(kBaseColour.x()), float(kBaseColour.y()),
                float(kBaseColour.z()), 1.f);
  drawMesh(g.base);
}

// Spheres, back to front (painter's order), blended with their analytic edge
// coverage. Measured on llvmpipe (instructions per frame, callgrind, 720p),
// this single pass beats drawing the interiors front to back with early
// depth rejection, then the blended edges back to front against them: with
// the hidden spheres left out and point sprites, 151.5 vs 179.3 M for 2175
// spheres, 298.8 vs 386.5 M for 15000 (docs/benchmarks.md): llvmpipe still
// rasterizes every 4x4 block whose fragments fail the depth test, and blends
// a whole block as soon as one pixel is left, so a second pass over every
// square costs more than the shading it saves; the view depth of the test
// also orders touching neighbours off the view axis unlike the painter's
// distance. Each square writes its centre's depth (for the glass and the rims
// drawn after); for the depth test against the pan see drawSpheres().
// Here the CPU side: the order, the hidden spheres left out, the vertices.
void Renderer::prepareSpheres(const FrameView& v, const sim::Frame& frame,
                              const std::vector<Rgba>& particle_colours) {
  Gl& g = *gl_;
  const CameraState& cam = v.camera;
  const std::size_t n = frame.position.size();
  g.keys.clear();
  spheres_drawn_ = 0;
  const Vec3 forward = (cam.target - cam.eye).normalized();
  for (std::size_t i = 0; i < n; ++i) {
    if (!particle_colours.empty() && particle_colours[i].a == 0) continue;
    if (v.cut && v.cut->head<3>().dot(frame.position[i]) + (*v.cut)[3] < 0) continue;
    // Painter's order of equal, non-overlapping spheres: distance from the
    // eye (perspective), depth along the view (orthographic).
    const Vec3 rel = frame.position[i] - cam.eye;
    const float dist = std::max(0.0f, float(cam.orthographic ? rel.dot(forward) : rel.norm()));
    std::uint32_t bits;
    std::memcpy(&bits, &dist, 4);  // non-negative floats order as their bits
    g.keys.push_back((std::uint64_t(~bits) << 32) | std::uint32_t(i));  // farthest first
  }
  std::sort(g.keys.begin(), g.keys.end());
  dropHiddenSpheres(v, frame);
  const std::size_t spheres = g.keys.size();
  spheres_drawn_ = spheres;
  if (spheres == 0) return;
  // Point sprites where they draw every sphere whole, else four corners each.
  const bool quads = !spritesFit(v, frame);
  g.sphere_quads = quads;
  const std::size_t per_sphere = quads ? 4 : 1;
  g.sphere_vertices.resize(per_sphere * spheres);
  const float radius = float(particleRadius());
  for (std::size_t k = 0; k < spheres; ++k) {
    const std::size_t i = std::size_t(g.keys[k] & 0xffffffffu);
    const Vec3& p = frame.position[i];
    const Rgba c = particle_colours.empty() ? kDefaultParticle : particle_colours[i];
    for (std::uint8_t corner = 0; corner < per_sphere; ++corner)
      g.sphere_vertices[per_sphere * k + corner] =
          SphereVertex{float(p.x()), float(p.y()), float(p.z()), radius, {c.r, c.g, c.b, corner}};
  }
}

// The prepared spheres (prepareSpheres), drawn.
void Renderer::drawSpheres(const FrameView& v) {
  Gl& g = *gl_;
  const std::size_t spheres = g.keys.size();
  if (spheres == 0) return;
  const bool quads = g.sphere_quads;
  const CameraState& cam = v.camera;
  useSceneProgram(g.sphere_prog, v);
  gl::Uniform1f(uniformOf(g.sphere_prog, "u_pixel"), float(v.pixel));
  gl::Uniform2f(uniformOf(g.sphere_prog, "u_viewport"), float(config_.width),
                float(config_.height));
  gl::Uniform1i(uniformOf(g.sphere_prog, "u_quads"), quads ? 1 : 0);
  // The square's margin around the pixels the fragment shader keeps: an
  // eighth of a pixel for the rounding of q and of the rasterizer's sub-pixel
  // grid; multisampled, half a pixel more, so that every sample of a kept
  // pixel is inside the square (a fragment's colour goes to its covered
  // samples). A whole pixel around the silhouette, as before, cost 2-3 % more
  // instructions per frame (docs/benchmarks.md).
  gl::Uniform1f(uniformOf(g.sphere_prog, "u_margin"), samples_ > 1 ? 0.625f : 0.125f);
  gl::Enable(GL_PROGRAM_POINT_SIZE);
  gl::BindVertexArray(g.sphere_vao);
  gl::BindBuffer(GL_ARRAY_BUFFER, g.sphere_vbo);
  gl::BufferData(GL_ARRAY_BUFFER, GLsizeiptr(g.sphere_vertices.size() * sizeof(SphereVertex)),
                 g.sphere_vertices.data(), GL_STREAM_DRAW);
  if (quads) bindQuadIndices(g.quad_ibo, spheres);
  gl::Enable(GL_BLEND);
  gl::BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ZERO, GL_ONE);
  // Spheres among themselves: the painter's order alone (a depth test would
  // use the view depth, which orders touching neighbours off the view axis
  // slightly differently). Against the pan drawn so far (bottom, base band):
  // only an eye below the bottom plane can see the bottom in front of a
  // sphere; then the depth test is on.
  const bool eye_above_bottom = v.pose.normal.dot(cam.eye) > kinematics_.bottomOffset();
  gl::DepthFunc(eye_above_bottom ? GL_ALWAYS : GL_LESS);
  // The cut-away keeps or drops whole spheres by their centres (above):
  // sphere.vert.glsl writes no clip distance.
  gl::Disable(GL_CLIP_DISTANCE0);
  if (quads)
    gl::DrawElements(GL_TRIANGLES, GLsizei(6 * spheres), GL_UNSIGNED_INT, nullptr);
  else
    gl::DrawArrays(GL_POINTS, 0, GLsizei(spheres));
  if (v.cut) gl::Enable(GL_CLIP_DISTANCE0);
  gl::DepthFunc(GL_LESS);
}

namespace {

// The opaque mask of dropHiddenSpheres holds 0 or 1 per pixel; its spans are
// a few dozen pixels, tested and set eight at a time (the last eight
// overlapping) instead of by calls to memchr and memset.
constexpr std::uint64_t kAllOpaque = 0x0101010101010101u;

// Whether any of the n >= 1 bytes from p is 0.
bool anyClear(const std::uint8_t* p, std::size_t n) {
  std::uint64_t word;
  if (n < 8) {
    std::uint32_t half;
    if (n < 4) {
      for (std::size_t i = 0; i < n; ++i)
        if (p[i] == 0) return true;
      return false;
    }
    std::memcpy(&half, p, 4);
    const bool first = half != std::uint32_t(kAllOpaque);
    std::memcpy(&half, p + n - 4, 4);
    return first || half != std::uint32_t(kAllOpaque);
  }
  for (std::size_t i = 0; i + 8 <= n; i += 8) {
    std::memcpy(&word, p + i, 8);
    if (word != kAllOpaque) return true;
  }
  std::memcpy(&word, p + n - 8, 8);
  return word != kAllOpaque;
}

// int(std::floor(x)) and int(std::ceil(x)) for |x| < 2^31, the same values
// in a conversion and a compare: without SSE4.1's roundsd (not in a portable
// build) std::floor and std::ceil are longer sequences, which were 30 % of
// dropHiddenSpheres' instructions.
int floorToInt(double x) {
  const int i = int(x);  // towards zero
  return i - (double(i) > x);
}
int ceilToInt(double x) {
  const int i = int(x);
  return i + (double(i) < x);
}

// Sets the n >= 1 bytes from p to 1.
void setAll(std::uint8_t* p, std::size_t n) {
  if (n < 8) {
    if (n < 4) {
      for (std::size_t i = 0; i < n; ++i) p[i] = 1;
      return;
    }
    const auto half = std::uint32_t(kAllOpaque);
    std::memcpy(p, &half, 4);
    std::memcpy(p + n - 4, &half, 4);
    return;
  }
  for (std::size_t i = 0; i + 8 <= n; i += 8) std::memcpy(p + i, &kAllOpaque, 8);
  std::memcpy(p + n - 8, &kAllOpaque, 8);
}

}  // namespace

// Drops from g.keys (farthest first) the spheres that no pixel of the frame
// shows: every fragment one would draw (where sphere.frag.glsl does not
// discard it) is drawn over, later in the painter's order, by a fragment of
// a nearer sphere with coverage 1, which replaces its colour and its depth
// exactly (alpha 1, depth always written). Nearest first, each sphere's
// fragments are tested against the pixels the nearer ones made opaque, then
// its own opaque pixels are added. The silhouette is the ellipse the vertex
// shader maps to q <= 1 (the same linear map, in double); the tested
// ellipse is a quarter pixel wider than the fragments drawn and the opaque
// one a quarter pixel narrower than coverage 1, so a dropped sphere is one
// that would not have changed a pixel. Pixels outside the picture (scissor)
// or the viewport take no fragment.
void Renderer::dropHiddenSpheres(const FrameView& v, const sim::Frame& frame) {
  Gl& g = *gl_;
  const int w = config_.width, h = config_.height;
  const FrameMargins& m = config_.margins;
  const int x_lo = m.left, x_hi = w - m.right, y_lo = m.bottom, y_hi = h - m.top;  // GL rows
  g.opaque.assign(std::size_t(w) * std::size_t(h), 0);
  g.opaque_x0 = x_hi, g.opaque_x1 = x_lo, g.opaque_y0 = y_hi, g.opaque_y1 = y_lo;
  const double r = particleRadius();
  const Mat4 to_clip = v.proj;
  auto toWindow = [&](const Vec3& view_pos) {
    const Eigen::Vector4d c = to_clip * view_pos.homogeneous();
    return Eigen::Vector2d((c.x() / c.w() * 0.5 + 0.5) * w, (c.y() / c.w() * 0.5 + 0.5) * h);
  };
  std::size_t kept = g.keys.size();
  for (std::size_t k = g.keys.size(); k-- > 0;) {
    const Vec3 c =
        (v.view * frame.position[std::size_t(g.keys[k] & 0xffffffffu)].homogeneous()).head<3>();
    Vec3 u, vv;
    double s, px;
    if (v.camera.orthographic) {
      u = Vec3::UnitX(), vv = Vec3::UnitY();
      s = r, px = v.pixel;
    } else {
      const double d = c.norm();
      if (!(c.z() < 0) || d * d - r * r <= 1e-12 * d * d) continue;  // kept, marks nothing
      const Vec3 wdir = -c / d;
      u = (std::abs(wdir.y()) < 0.99 ? Vec3::UnitY() : Vec3::UnitX()).cross(wdir).normalized();
      vv = wdir.cross(u);
      s = r * d / std::sqrt(d * d - r * r);
      px = v.pixel * d;
    }
    const double extent = 1 + px / s;
    const Eigen::Vector2d centre = toWindow(c);
    Eigen::Matrix2d to_window;  // q -> window offset [pixels]
    to_window.col(0) = (toWindow(c + extent * s * u) - toWindow(c - extent * s * u)) / (2 * extent);
    to_window.col(1) =
        (toWindow(c + extent * s * vv) - toWindow(c - extent * s * vv)) / (2 * extent);
    if (!(std::abs(to_window.determinant()) > 1e-12)) continue;
    const Eigen::Matrix2d to_q = to_window.inverse();
    const Eigen::Matrix2d quadric = to_q.transpose() * to_q;  // |q|^2 = o^T quadric o
    const double edge = s / px;
    const double drawn = 1 + 0.5 / edge + 0.25 / edge, opaque = 1 - 0.5 / edge - 0.25 / edge;
    // The pixel centres x + 0.5 of row y inside the ellipse |q| < radius,
    // a x'^2 + 2 b x' y' + c y'^2 < radius^2 about the centre: [x0, x1], the
    // roots x' = -b/a y' +- sqrt((b^2 - a c) / a^2 y'^2 + radius^2 / a) per
    // row from coefficients taken once per sphere. (Rounded otherwise than
    // the roots' textbook form, by units in the last place: the quarter pixel
    // of either ellipse's margin is what keeps the pixels drawn unchanged.)
    const double a = quadric(0, 0), b = quadric(0, 1), cc = quadric(1, 1);
    const double slope = -b / a, curvature = (b * b - a * cc) / (a * a);
    const double drawn_sq = drawn * drawn / a, opaque_sq = opaque * opaque / a;
    auto span = [&](int y, double radius_sq, int& x0, int& x1) {
      const double dy = y + 0.5 - centre.y();
      const double t = curvature * dy * dy + radius_sq;
      if (!(t >= 0)) return false;
      const double half = std::sqrt(t), mid = centre.x() - 0.5 + slope * dy;
      x0 = ceilToInt(mid - half);
      x1 = floorToInt(mid + half);
      return x0 <= x1;
    };
    // Rows the drawn ellipse reaches: |dy| <= radius / sqrt(the quadric's y-y
    // entry of its inverse)^-1, i.e. radius * |row 1 of to_window|.
    const double reach_y = drawn * to_window.row(1).norm() + 1;
    const int row0 = std::max(y_lo, floorToInt(centre.y() - reach_y));
    const int row1 = std::min(y_hi - 1, ceilToInt(centre.y() + reach_y));
    bool shows = false;
    for (int y = row0; y <= row1 && !shows; ++y) {
      int x0, x1;
      if (!span(y, drawn_sq, x0, x1)) continue;
      x0 = std::max(x0, x_lo), x1 = std::min(x1, x_hi - 1);
      if (x0 > x1) continue;
      const std::uint8_t* row = g.opaque.data() + std::size_t(y) * std::size_t(w);
      shows = anyClear(row + x0, std::size_t(x1 - x0 + 1));
    }
    // A sphere wholly outside the picture has no fragment either.
    if (!shows) {
      g.keys[k] = ~std::uint64_t(0);  // dropped below
      --kept;
      continue;
    }
    // A sphere under a pixel and a half across has no pixel of coverage 1.
    if (!(opaque > 0)) continue;
    for (int y = row0; y <= row1; ++y) {
      int x0, x1;
      if (!span(y, opaque_sq, x0, x1)) continue;
      x0 = std::max(x0, x_lo), x1 = std::min(x1, x_hi - 1);
      if (x0 <= x1)
        setAll(g.opaque.data() + std::size_t(y) * std::size_t(w) + x0, std::size_t(x1 - x0 + 1));
    }
    // The box of the marked pixels, widened to the drawn ellipse's rows and
    // columns (per sphere: cheaper than per span).
    const double reach_x = drawn * to_window.row(0).norm() + 1;
    g.opaque_x0 = std::min(g.opaque_x0, std::max(x_lo, floorToInt(centre.x() - reach_x)));
    g.opaque_x1 = std::max(g.opaque_x1, std::min(x_hi, ceilToInt(centre.x() + reach_x) + 1));
    g.opaque_y0 = std::min(g.opaque_y0, row0), g.opaque_y1 = std::max(g.opaque_y1, row1 + 1);
  }
  if (kept == g.keys.size()) return;
  g.keys.erase(std::remove(g.keys.begin(), g.keys.end(), ~std::uint64_t(0)), g.keys.end());
}

// With the eye above the bottom, the spheres are drawn over the pan without a
// depth test (drawSpheres): a pixel inside an opaque sphere interior
// (dropHiddenSpheres' mask) ends with that sphere's colour and depth whatever
// the bottom drew there. In each band of 64 rows (llvmpipe's tile rows), the
// widest run of columns that the mask covers in every row of the band is
// left out of the disk's scissor: drawPanBottom draws the disk once per
// rectangle of the rest (left and right of each run; the rows between bands
// with a run whole), the same triangles each time, so each pixel it writes
// is shaded as before (llvmpipe shades whole 4x4 blocks, derivatives
// included; the scissor masks writes only). Writing the mask's 4x4 blocks
// into the depth buffer before the bottom instead cost more than the
// shading it saved (docs/benchmarks.md).
void Renderer::scissorBottomOutsideSpheres(const FrameView& v) {
  Gl& g = *gl_;
  g.bottom_scissors.clear();
  if (!(v.pose.normal.dot(v.camera.eye) > kinematics_.bottomOffset())) return;
  constexpr int kBand = 64, kWord = 8;
  constexpr int kMinRun = 32;  // narrower runs save less than two more draws cost
  const int w = config_.width;
  const FrameMargins& m = config_.margins;
  const int x_lo = m.left, x_hi = w - m.right, y_lo = m.bottom, y_hi = config_.height - m.top;
  const int word0 = g.opaque_x0 / kWord, word1 = std::min(g.opaque_x1, w) / kWord;
  if (word0 >= word1) return;
  int rest_y0 = y_lo;  // rows [rest_y0, band) drawn whole
  for (int band = (y_lo / kBand) * kBand; band < y_hi; band += kBand) {
    const int y0 = std::max(band, y_lo), y1 = std::min(band + kBand, y_hi);
    if (y0 < g.opaque_y0 || y1 > g.opaque_y1) continue;
    g.band_opaque.assign(std::size_t(word1 - word0), ~std::uint64_t(0));
    for (int y = y0; y < y1; ++y) {
      const std::uint8_t* row = g.opaque.data() + std::size_t(y) * std::size_t(w);
      for (int k = word0; k < word1; ++k) {
        std::uint64_t word;
        std::memcpy(&word, row + std::size_t(kWord * k), kWord);
        g.band_opaque[std::size_t(k - word0)] &= word;
      }
    }
    int run_x0 = 0, run_x1 = 0;  // the widest run of whole words, [x0, x1)
    for (int k = word0, start = -1; k <= word1; ++k) {
      const bool whole = k < word1 && g.band_opaque[std::size_t(k - word0)] == kAllOpaque;
      if (whole && start < 0) start = k;
      if (!whole && start >= 0) {
        if (kWord * (k - start) > run_x1 - run_x0) run_x0 = kWord * start, run_x1 = kWord * k;
        start = -1;
      }
    }
    if (run_x1 - run_x0 < kMinRun) continue;
    if (rest_y0 < y0) g.bottom_scissors.push_back({x_lo, rest_y0, x_hi - x_lo, y0 - rest_y0});
    if (run_x0 > x_lo) g.bottom_scissors.push_back({x_lo, y0, run_x0 - x_lo, y1 - y0});
    if (run_x1 < x_hi) g.bottom_scissors.push_back({run_x1, y0, x_hi - run_x1, y1 - y0});
    rest_y0 = y1;
  }
  if (!g.bottom_scissors.empty() && rest_y0 < y_hi)
    g.bottom_scissors.push_back({x_lo, rest_y0, x_hi - x_lo, y_hi - rest_y0});
}

// Whether the spheres of g.keys can all be drawn as point sprites: GL drops
// a point whose centre leaves the viewport (the visible part of a sphere at
// the frame's edge would vanish) and caps its size (GL_POINT_SIZE_RANGE, 255
// pixels on llvmpipe). Conservative: a sprite's half side is taken as 1.5
// times the sphere's radius in pixels plus 2.
bool Renderer::spritesFit(const FrameView& v, const sim::Frame& frame) const {
  const Gl& g = *gl_;
  const Mat4 to_clip = v.proj * v.view;
  const double r = particleRadius(), w = config_.width, h = config_.height;
  for (const std::uint64_t key : g.keys) {
    const Eigen::Vector4d clip =
        to_clip * frame.position[std::size_t(key & 0xffffffffu)].homogeneous();
    if (clip.w() <= 0) continue;  // behind the eye: clipped either way
    const double depth = v.camera.orthographic ? 1.0 : clip.w() - r;
    if (depth <= 0) return false;
    const double half = 1.5 * r / (v.pixel * depth) + 2;
    if (2 * half > g.max_point_size) return false;
    const double x = (clip.x() / clip.w() + 1) * 0.5 * w, y = (clip.y() / clip.w() + 1) * 0.5 * h;
    const bool centre_inside = x >= 0 && x <= w && y >= 0 && y <= h;
    const bool reaches_inside = x > -half && x < w + half && y > -half && y < h + half;
    if (!centre_inside && reaches_inside) return false;
  }
  return true;
}

// Glass: the wall (far half seen from inside, then the near half), then the
// lid, blended over everything so far without depth writes. The wall is lit
// per vertex (glass.vert.glsl): its large translucent area then costs
// llvmpipe 19 M instructions less per frame (N = 2175, 1280x720) than
// lighting it per fragment, for colours within 1-2 levels of that (up to 19
// at a few silhouette pixels).
void Renderer::drawGlass(const FrameView& v) {
  Gl& g = *gl_;
  gl::Enable(GL_BLEND);
  gl::BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ZERO, GL_ONE);
  gl::DepthMask(GL_FALSE);
  auto useGlass = [&](GLuint program, double alpha_inside, double alpha_outside) {
    useSceneProgram(program, v);
    gl::Uniform4f(uniformOf(program, "u_colour"), float(kGlassColour.x()), float(kGlassColour.y()),
                  float(kGlassColour.z()), 1.f);
    gl::Uniform1f(uniformOf(program, "u_alpha_inside"), float(alpha_inside));
    gl::Uniform1f(uniformOf(program, "u_alpha_outside"), float(alpha_outside));
  };
  if (config_.show_wall) {
    useGlass(g.glass_prog, kGlassInside, kGlassOutside);
    gl::Enable(GL_CULL_FACE);
    gl::CullFace(GL_FRONT);
    drawMesh(g.wall);
    gl::CullFace(GL_BACK);
    drawMesh(g.wall);
    gl::Disable(GL_CULL_FACE);
  }
  if (config_.show_lid && sim_.pan.has_lid) {
    useGlass(g.mesh_prog, kLidGlass, kLidGlass);
    gl::Uniform1i(uniformOf(g.mesh_prog, "u_glass"), 1);
    drawMesh(g.lid);
  }
}

// One batch of antialiased segments in one draw (line.vert.glsl): half widths
// in metres (`world_width`) or pixels, shaded as a lit tube or flat, moved
// `depth_offset` metres towards the eye.
void Renderer::drawLineBatch(const FrameView& v, const LineBatch& batch, bool world_width,
                             bool tube_shading, double depth_offset) {
  if (batch.lines.empty()) return;
  Gl& g = *gl_;
  useSceneProgram(g.line_prog, v);
  gl::Uniform1i(uniformOf(g.line_prog, "u_world_width"), world_width ? 1 : 0);
  gl::Uniform1i(uniformOf(g.line_prog, "u_tube"), tube_shading ? 1 : 0);
  gl::Uniform1f(uniformOf(g.line_prog, "u_px_per_m"), float(1.0 / v.pixel));
  gl::Uniform1f(uniformOf(g.line_prog, "u_depth_offset"), float(depth_offset));
  gl::Uniform2f(uniformOf(g.line_prog, "u_viewport"), float(config_.width), float(config_.height));
  const std::size_t quads = batch.lines.size() / 4;
  gl::BindVertexArray(g.line_vao);
  bindQuadIndices(g.quad_ibo, quads);
  gl::BindBuffer(GL_ARRAY_BUFFER, g.line_vbo);
  gl::BufferData(GL_ARRAY_BUFFER, GLsizeiptr(batch.lines.size() * sizeof(LineVertex)),
                 batch.lines.data(), GL_STREAM_DRAW);
  gl::DrawElements(GL_TRIANGLES, GLsizei(6 * quads), GL_UNSIGNED_INT, nullptr);
}

// The rims as lit tubes, depth tested: the bottom edge, the base band's foot,
// the wall's top and the lid's edge.
void Renderer::drawRims(const FrameView& v) {
  const double R = sim_.pan.radius, tube = tubeRadius(sim_);
  const Vec3 e1 = v.orientation.col(0), e2 = v.orientation.col(1), nrm = v.pose.normal;
  const Vec3& C = v.pose.centre;
  LineBatch rims;
  rims.circle(C, e1, e2, R, tube, kRimColour, 1.0);  // bottom edge
  rims.circle(C - baseThickness(sim_) * nrm, e1, e2, R, 0.5 * tube, kRimColour,
              1.0);  // base band's foot
  if (config_.show_wall) rims.circle(C + wall_height_ * nrm, e1, e2, R, tube, kRimColour, 1.0);
  const bool lid = config_.show_lid && sim_.pan.has_lid;
  if (lid && (!config_.show_wall || std::abs(wall_height_ - sim_.pan.lid_height) > 1e-9 * R))
    rims.circle(C + sim_.pan.lid_height * nrm, e1, e2, R, tube, kRimColour, 1.0);
  gl::DepthFunc(GL_LEQUAL);
  drawLineBatch(v, rims, true, true, 1.5 * tube);
  gl::DepthFunc(GL_LESS);
}

// The scene arrows (SceneArrow), depth tested against the spheres (which
// wrote their centres' depth): an arrow passes behind every sphere whose
// centre is nearer the eye. Each arrow is one quad (arrow.*.glsl) holding its
// dark outline and the white arrow over it, drawn in the arrows' order (no
// depth writes here). Drawn as two segments of outline and two of core, the
// arrows took four quads each: llvmpipe's setup of their triangles, not
// their shading, was most of the pass (docs/benchmarks.md).
void Renderer::prepareSceneArrows(const FrameView& v, const std::vector<SceneArrow>& arrows) {
  Gl& g = *gl_;
  g.arrow_vertices.clear();
  for (const SceneArrow& a : arrows) {
    const double len = (project(a.tip, v.time) - project(a.tail, v.time)).norm();
    if (!(len >= 1)) continue;
    const double head = std::min(0.4 * len, 9.0);
    ArrowVertex corner{};
    for (int k = 0; k < 3; ++k) corner.tail[k] = float(a.tail[k]), corner.tip[k] = float(a.tip[k]);
    corner.tail[3] = float(head / len);
    corner.tip[3] = float(head);
    for (int k = 0; k < 4; ++k) {
      corner.corner = float(k);
      g.arrow_vertices.push_back(corner);
    }
  }
}

// The prepared arrows (prepareSceneArrows), drawn.
void Renderer::drawSceneArrows(const FrameView& v) {
  Gl& g = *gl_;
  if (g.arrow_vertices.empty()) return;
  useSceneProgram(g.arrow_prog, v);
  gl::Uniform2f(uniformOf(g.arrow_prog, "u_viewport"), float(config_.width), float(config_.height));
  // Half widths [pixels]: the outline's shaft, its head beyond the core's
  // head, its tip; the core's shaft.
  gl::Uniform4f(uniformOf(g.arrow_prog, "u_widths"), 1.7f, 1.0f, 0.75f, 0.8f);
  // The colours as bytes, as the line vertices carry them.
  auto setColour = [&](const char* name, const Vec3& c, double alpha) {
    gl::Uniform4f(uniformOf(g.arrow_prog, name), toByte(c.x()) / 255.f, toByte(c.y()) / 255.f,
                  toByte(c.z()) / 255.f, toByte(alpha) / 255.f);
  };
  setColour("u_outline", kSceneArrowOutline, 0.8);
  setColour("u_core", kSceneArrowColour, 1.0);
  const std::size_t quads = g.arrow_vertices.size() / 4;
  gl::BindVertexArray(g.arrow_vao);
  bindQuadIndices(g.quad_ibo, quads);
  gl::BindBuffer(GL_ARRAY_BUFFER, g.arrow_vbo);
  gl::BufferData(GL_ARRAY_BUFFER, GLsizeiptr(g.arrow_vertices.size() * sizeof(ArrowVertex)),
                 g.arrow_vertices.data(), GL_STREAM_DRAW);
  // arrow.frag.glsl writes premultiplied colours.
  gl::BlendFuncSeparate(GL_ONE, GL_ONE_MINUS_SRC_ALPHA, GL_ZERO, GL_ONE);
  gl::DrawElements(GL_TRIANGLES, GLsizei(6 * quads), GL_UNSIGNED_INT, nullptr);
  gl::BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ZERO, GL_ONE);
}

// The guides (show_guides), on top of everything and not cut away: the orbit
// of C, the horizontal direction of n as an arrow from C, a dot at C.
void Renderer::drawGuides(const FrameView& v) {
  if (!config_.show_guides) return;
  const double R = sim_.pan.radius;
  const Vec3& C = v.pose.centre;
  const Vec3& nrm = v.pose.normal;
  const double A = sim_.pan.orbit_radius;
  LineBatch guides;
  // Orbit of C: the horizontal circle of radius A_c about the origin.
  if (A > 0)
    guides.circle(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY(), A, 1.2, kOrbitColour, 0.95, 96);
  // Horizontal direction of n, drawn in the bottom plane from C: it points
  // to the pan's low side.
  Vec3 d(nrm.x(), nrm.y(), 0);
  if (d.norm() > 1e-12) {
    d -= d.dot(nrm) * nrm;
    d.normalize();
    const double len = 0.6 * R, head = 0.1 * R;
    const Vec3 neck = C + (len - head) * d, tip = C + len * d;
    const double px_per_m =
        1.0 / v.pixel / (v.camera.orthographic ? 1.0 : (C - v.camera.eye).norm());
    const double shaft_px = std::max(1.5, 0.012 * R * px_per_m),
                 head_px = std::max(4.0, 0.045 * R * px_per_m);
    guides.segment(C, neck, shaft_px, shaft_px, kArrowColour, 0.95, true, false);
    guides.segment(neck, tip, head_px, 0.0, kArrowColour, 0.95, false, false);
  }
  guides.segment(C, C, 3.5, 3.5, kOrbitColour, 1.0);  // a dot at C
  gl::Disable(GL_CLIP_DISTANCE0);
  gl::Disable(GL_DEPTH_TEST);
  drawLineBatch(v, guides, false, false, 0.0);
  gl::Enable(GL_DEPTH_TEST);
}

// Back to the state the frame began in.
void Renderer::endPicture() {
  gl::Disable(GL_CLIP_DISTANCE0);
  gl::Disable(GL_BLEND);
  gl::Disable(GL_SCISSOR_TEST);
  gl::DepthMask(GL_TRUE);
  gl::ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
}

// Resolves the frame (if multisampled) and reads it back into `image`'s
// buffer as a top-down image in `layout` (GL rows are bottom-up:
// GL_MESA_pack_invert reads them top-down where the driver has it, else the
// rows are swapped after reading).
Image Renderer::readBack(double time, PixelLayout layout, Image image) {
  Gl& g = *gl_;
  const int w = config_.width, h = config_.height;
  if (samples_ > 1) {
    gl::BindFramebuffer(GL_READ_FRAMEBUFFER, g.fbo);
    gl::BindFramebuffer(GL_DRAW_FRAMEBUFFER, g.resolve_fbo);
    gl::BlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    gl::BindFramebuffer(GL_FRAMEBUFFER, g.resolve_fbo);
  }
  if (!g.pack_invert)
    g.pack_invert = !config_.without_pack_invert && hasExtension("GL_MESA_pack_invert");
  gl::ReadBuffer(GL_COLOR_ATTACHMENT0);
  gl::PixelStorei(GL_PACK_ALIGNMENT, 1);
  if (*g.pack_invert) gl::PixelStorei(kPackInvertMesa, GL_TRUE);
  image.width = w;
  image.height = h;
  image.layout = layout;
  image.pixels.resize(std::size_t(w) * h * 4);  // a reused buffer of this size stays untouched
  gl::ReadPixels(0, 0, w, h, layout == PixelLayout::Bgra ? GL_BGRA : GL_RGBA, GL_UNSIGNED_BYTE,
                 image.pixels.data());
  if (*g.pack_invert) {
    gl::PixelStorei(kPackInvertMesa, GL_FALSE);
  } else {
    const auto row = std::ptrdiff_t(w) * 4;
    for (int y = 0; y < h / 2; ++y)
      std::swap_ranges(image.pixels.begin() + y * row, image.pixels.begin() + (y + 1) * row,
                       image.pixels.begin() + (h - 1 - y) * row);
  }
  const GLenum err = gl::GetError();
  if (err != GL_NO_ERROR)
    throw Error("OpenGL error " + hex(err) +
                " while rendering the frame at t = " + std::to_string(time));
  return image;
}

}  // namespace panflow::render
