# Writes OUT: a C++ source defining panflow::render::embeddedShader(name),
# returning the text of shaders/<name> (nullptr if there is none) for the
# stage files (*.vert.glsl, *.frag.glsl). A line `#include "file.glsl"` in
# one is replaced by the text of shaders/file.glsl (the code several shaders
# share; GLSL itself has no includes).
separate_arguments(files UNIX_COMMAND "${FILES}")
set(body "// Generated from shaders/*.glsl by embed_shaders.cmake. Do not edit.\n#include <cstring>\nnamespace panflow::render {\nconst char* embeddedShader(const char* name) {\n")
foreach(f ${files})
  get_filename_component(n ${f} NAME)
  if(NOT n MATCHES "\\.(vert|frag)\\.glsl$")
    continue()
  endif()
  get_filename_component(dir ${f} DIRECTORY)
  file(READ ${f} text)
  while(text MATCHES "#include \"([A-Za-z0-9_.]+)\"")
    set(directive "${CMAKE_MATCH_0}")
    set(included_path "${dir}/${CMAKE_MATCH_1}")
    if(NOT EXISTS "${included_path}")
      message(FATAL_ERROR "${n}: ${directive}: no ${included_path}")
    endif()
    file(READ "${included_path}" included)
    string(REPLACE "${directive}" "${included}" text "${text}")
  endwhile()
  string(APPEND body "  if (std::strcmp(name, \"${n}\") == 0) return R\"panflow_glsl(${text})panflow_glsl\";\n")
endforeach()
string(APPEND body "  return nullptr;\n}\n}  // namespace panflow::render\n")
file(WRITE ${OUT} "${body}")
