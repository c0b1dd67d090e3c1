# Figures and 2D overlays on Cairo (PNG through the raster surface, SVG and
# PDF from the same drawing). No GL: sees fields, measures and results.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo cairo-ft cairo-svg cairo-pdf)
find_package(Freetype REQUIRED)

add_library(panflow_figures
  canvas.cpp
  text.cpp
  overlay2d.cpp
  figure.cpp
  plot.cpp
  sweep_figures.cpp
  chart_figures.cpp
  inline_svg.cpp
  run_figures.cpp
  movie_layout.cpp
)
target_link_libraries(panflow_figures PUBLIC panflow_analysis PkgConfig::CAIRO PRIVATE Freetype::Freetype)
target_compile_definitions(panflow_figures PRIVATE
  PANFLOW_FONT_PATH="/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf")
