#include "panflow/render/context.hpp"

// gl_api.hpp (glcorearb.h) before osmesa.h (GL/gl.h): gl.h would hide
// glcorearb's GL 1.x function-pointer types.
#include "gl_api.hpp"
// clang-format off
#include <GL/osmesa.h>
// clang-format on

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <mutex>
#include <string>
#include <thread>
#include <type_traits>

#include "panflow/core/error.hpp"

#if defined(__SANITIZE_ADDRESS__)
// Mesa 22's OSMesa keeps ~320 bytes per context (state-tracker framebuffer
// objects made by OSMesaMakeCurrent) past OSMesaDestroyContext, even when the
// context is released first: not ours to free, so LeakSanitizer is told to
// ignore allocations made inside libOSMesa (in every binary that renders).
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libOSMesa.so\n";
}
#endif

namespace panflow::render {

namespace gl {
#define PANFLOW_GL_DEFINE(type, name) type name = nullptr;
PANFLOW_GL_FUNCTIONS(PANFLOW_GL_DEFINE)
#undef PANFLOW_GL_DEFINE

void load(const GlContext& context) {
  static std::mutex mutex;
  static bool loaded = false;
  std::lock_guard<std::mutex> lock(mutex);
  if (loaded) return;
#define PANFLOW_GL_LOAD(type, fn)                                                            \
  fn = reinterpret_cast<type>(context.procAddress("gl" #fn));                                \
  if (!fn)                                                                                   \
    throw Error("OpenGL function gl" #fn " is not available from " + context.description() + \
                " (the renderer needs OpenGL 3.3 core)");
  PANFLOW_GL_FUNCTIONS(PANFLOW_GL_LOAD)
#undef PANFLOW_GL_LOAD
  loaded = true;
}
}  // namespace gl

namespace {

// libOSMesa is opened on the first context, not linked: it brings libLLVM
// and about 50 MB of resident pages at load time, which the commands that
// never render (simulate, sweep workers, chart) need not pay
// (docs/benchmarks.md, "Memory of the run and of the engine").
struct OsMesaApi {
  decltype(&OSMesaCreateContextAttribs) createContextAttribs;
  decltype(&OSMesaGetCurrentContext) getCurrentContext;
  decltype(&OSMesaMakeCurrent) makeCurrent;
  decltype(&OSMesaDestroyContext) destroyContext;
  decltype(&OSMesaGetProcAddress) getProcAddress;
};

const OsMesaApi& osMesa() {
  static const OsMesaApi api = [] {
    void* library = nullptr;
    std::string tried;
    for (const char* name : {PANFLOW_OSMESA_SONAME, "libOSMesa.so"}) {
      library = dlopen(name, RTLD_NOW | RTLD_LOCAL);
      if (library) break;
      tried += std::string(tried.empty() ? "" : "; ") + dlerror();
    }
    if (!library)
      throw Error("cannot load OSMesa (" + tried + "); is libosmesa6 from Mesa >= 20 installed?");
    auto find = [&](auto& function, const char* symbol) {
      function =
          reinterpret_cast<std::remove_reference_t<decltype(function)>>(dlsym(library, symbol));
      if (!function) throw Error(std::string("OSMesa has no ") + symbol);
    };
    OsMesaApi a{};
    find(a.createContextAttribs, "OSMesaCreateContextAttribs");
    find(a.getCurrentContext, "OSMesaGetCurrentContext");
    find(a.makeCurrent, "OSMesaMakeCurrent");
    find(a.destroyContext, "OSMesaDestroyContext");
    find(a.getProcAddress, "OSMesaGetProcAddress");
    return a;  // the library stays open for the life of the process
  }();
  return api;
}

// Process-wide settings that must precede the first llvmpipe screen.
void prepareProcess() {
  static std::once_flag once;
  std::call_once(once, [] {
    // llvmpipe raster threads: default to the core count (rendering notes).
    if (!std::getenv("LP_NUM_THREADS")) {
      const unsigned n = std::max(1u, std::thread::hardware_concurrency());
      setenv("LP_NUM_THREADS", std::to_string(n).c_str(), 0);
    }
    // No shader cache in ~/.cache: panflow writes nothing outside --out
    // (compiling panflow's few shaders anew costs milliseconds). A user's
    // own setting wins.
    setenv("MESA_SHADER_CACHE_DISABLE", "true", 0);
    // glibc's own malloc thresholds stay: raising M_MMAP_THRESHOLD to keep
    // llvmpipe's per-frame buffers mapped saved about 240 page faults per
    // 720p frame (under 1% of a frame's CPU time) and cost 11-15 MB of peak
    // memory in a run (docs/benchmarks.md).
  });
}

std::string glString(GLenum what) {
  const GLubyte* s = gl::GetString ? gl::GetString(what) : nullptr;
  return s ? reinterpret_cast<const char*>(s) : "?";
}

GLenum stageOf(const std::string& name) {
  auto ends = [&](const char* suffix) {
    const std::string s(suffix);
    return name.size() >= s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0;
  };
  if (ends(".vert.glsl") || ends(".vert")) return GL_VERTEX_SHADER;
  if (ends(".frag.glsl") || ends(".frag")) return GL_FRAGMENT_SHADER;
  if (ends(".geom.glsl") || ends(".geom")) return GL_GEOMETRY_SHADER;
  throw Error(
      "shader " + name +
      ": cannot tell the stage from the name (expected *.vert.glsl, *.frag.glsl or *.geom.glsl)");
}

}  // namespace

OsMesaContext::OsMesaContext() {
  prepareProcess();
  for (int version : {45, 33}) {
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           0,
                           OSMESA_STENCIL_BITS,
                           0,
                           OSMESA_PROFILE,
                           OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           version / 10,
                           OSMESA_CONTEXT_MINOR_VERSION,
                           version % 10,
                           0};
    context_ = osMesa().createContextAttribs(attribs, nullptr);
    if (context_) break;
  }
  if (!context_)
    throw Error(
        "OSMesa could not create an OpenGL 4.5 or 3.3 core-profile context "
        "(is libosmesa6 from Mesa >= 20 installed?)");
  makeCurrent();
  gl::load(*this);
  description_ = "OSMesa: " + glString(GL_VERSION) + ", " + glString(GL_RENDERER);
}

OsMesaContext::~OsMesaContext() {
  if (!context_) return;
  // Release it first: a context destroyed while current keeps its window
  // framebuffer referenced, which then leaks.
  const OsMesaApi& api = osMesa();
  if (api.getCurrentContext() == static_cast<OSMesaContext>(context_))
    api.makeCurrent(nullptr, nullptr, 0, 0, 0);
  api.destroyContext(static_cast<OSMesaContext>(context_));
}

void OsMesaContext::makeCurrent() {
  const OsMesaApi& api = osMesa();
  if (api.getCurrentContext() == static_cast<OSMesaContext>(context_)) return;
  if (!api.makeCurrent(static_cast<OSMesaContext>(context_), buffer_, GL_UNSIGNED_BYTE, 1, 1))
    throw Error("OSMesaMakeCurrent failed");
}

void* OsMesaContext::procAddress(const char* name) const {
  return reinterpret_cast<void*>(osMesa().getProcAddress(name));
}

std::unique_ptr<GlContext> createHeadlessContext() {
  return std::make_unique<OsMesaContext>();
}

unsigned compileShader(const std::string& file_name, const std::string& source) {
  const GLenum stage = stageOf(file_name);
  const GLuint shader = gl::CreateShader(stage);
  if (!shader)
    throw Error("shader " + file_name + ": glCreateShader failed (no current GL context?)");
  const char* text = source.c_str();
  gl::ShaderSource(shader, 1, &text, nullptr);
  gl::CompileShader(shader);
  GLint ok = 0;
  gl::GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    GLint length = 0;
    gl::GetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
    std::string log(std::max(length, 1), '\0');
    gl::GetShaderInfoLog(shader, length, nullptr, log.data());
    gl::DeleteShader(shader);
    while (!log.empty() && (log.back() == '\0' || log.back() == '\n')) log.pop_back();
    throw Error("shader " + file_name + " does not compile:\n" + log);
  }
  return shader;
}

unsigned linkProgram(const std::string& vertex_file, const std::string& vertex_source,
                     const std::string& fragment_file, const std::string& fragment_source) {
  const GLuint vs = compileShader(vertex_file, vertex_source);
  GLuint fs = 0;
  try {
    fs = compileShader(fragment_file, fragment_source);
  } catch (...) {
    gl::DeleteShader(vs);
    throw;
  }
  const GLuint program = gl::CreateProgram();
  gl::AttachShader(program, vs);
  gl::AttachShader(program, fs);
  gl::LinkProgram(program);
  gl::DeleteShader(vs);
  gl::DeleteShader(fs);
  GLint ok = 0;
  gl::GetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint length = 0;
    gl::GetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
    std::string log(std::max(length, 1), '\0');
    gl::GetProgramInfoLog(program, length, nullptr, log.data());
    gl::DeleteProgram(program);
    while (!log.empty() && (log.back() == '\0' || log.back() == '\n')) log.pop_back();
    throw Error("shader program " + vertex_file + " + " + fragment_file + " does not link:\n" +
                log);
  }
  return program;
}

unsigned linkProgram(const std::string& vertex_file, const std::string& fragment_file) {
  const char* vs = embeddedShader(vertex_file.c_str());
  const char* fs = embeddedShader(fragment_file.c_str());
  if (!vs)
    throw Error("shader " + vertex_file + " is not embedded (no shaders/" + vertex_file + ")");
  if (!fs)
    throw Error("shader " + fragment_file + " is not embedded (no shaders/" + fragment_file + ")");
  return linkProgram(vertex_file, vs, fragment_file, fs);
}

}  // namespace panflow::render
