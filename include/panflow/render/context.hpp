// Headless OpenGL contexts. The renderer draws into its own framebuffer
// object, so the context only has to provide a current core-profile GL 3.3+
// and a way to look functions up; OSMesa (llvmpipe) is the back end today,
// an EGL surfaceless one can replace it (OSMesa is gone from Mesa 25.1).
#pragma once

#include <memory>
#include <string>

namespace panflow::render {

class GlContext {
 public:
  virtual ~GlContext() = default;
  GlContext() = default;
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  // Makes this context current on the calling thread. Throws Error on failure.
  virtual void makeCurrent() = 0;
  // Address of a GL function (any version), nullptr if unknown.
  virtual void* procAddress(const char* name) const = 0;
  // "OSMesa: 4.5 (Core Profile) Mesa 22.3.6, llvmpipe (LLVM 15.0.6, 256 bits)".
  virtual std::string description() const = 0;
};

// OSMesa core-profile context (4.5, else 3.3) with a 1x1 default buffer that
// is never drawn to. The first one in the process sets LP_NUM_THREADS to the
// core count if unset and raises glibc's mmap/trim thresholds (llvmpipe's
// per-frame buffers otherwise page-fault back every frame; docs/benchmarks.md).
class OsMesaContext final : public GlContext {
 public:
  OsMesaContext();
  ~OsMesaContext() override;
  void makeCurrent() override;
  void* procAddress(const char* name) const override;
  std::string description() const override { return description_; }

 private:
  void* context_ = nullptr;  // OSMesaContext
  unsigned char buffer_[4] = {};
  std::string description_;
};

// The default headless context of this build (OSMesa), made current and with
// the GL functions loaded.
std::unique_ptr<GlContext> createHeadlessContext();

// Compiles one shader stage in the current context; the stage comes from the
// name ("*.vert.glsl", "*.frag.glsl", "*.geom.glsl"). Throws Error naming
// `file_name` with the driver's log. Returns the GL shader object.
unsigned compileShader(const std::string& file_name, const std::string& source);
// Compiles and links a program from two embedded shader files
// (embeddedShader(name)); throws Error naming the file(s) with the driver's log.
unsigned linkProgram(const std::string& vertex_file, const std::string& fragment_file);
// The same from explicit sources (for tests and generated shaders).
unsigned linkProgram(const std::string& vertex_file, const std::string& vertex_source,
                     const std::string& fragment_file, const std::string& fragment_source);

// Shader sources embedded from shaders/*.glsl at build time (nullptr if none).
const char* embeddedShader(const char* file_name);

}  // namespace panflow::render
