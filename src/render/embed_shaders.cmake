# Writes OUT: a C++ source defining panflow::render::embeddedShader(name),
# returning the text of shaders/<name> (nullptr if there is none).
separate_arguments(files UNIX_COMMAND "${FILES}")
set(body "// Generated from shaders/*.glsl by embed_shaders.cmake. Do not edit.\n#include <cstring>\nnamespace panflow::render {\nconst char* embeddedShader(const char* name) {\n")
foreach(f ${files})
  get_filename_component(n ${f} NAME)
  file(READ ${f} text)
  string(APPEND body "  if (std::strcmp(name, \"${n}\") == 0) return R\"panflow_glsl(${text})panflow_glsl\";\n")
endforeach()
string(APPEND body "  return nullptr;\n}\n}  // namespace panflow::render\n")
file(WRITE ${OUT} "${body}")
