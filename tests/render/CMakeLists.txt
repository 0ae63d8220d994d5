# Renderer tests run headless (OSMesa): no display or X server is needed.
imapsim_test(render_test
  SOURCES osmesa_renderer_test.cc frame_mesh_test.cc bitmap_font_test.cc legend_render_test.cc
          ${PROJECT_SOURCE_DIR}/render/lsan_suppressions.cc
  DEPS imapsim_render)
imapsim_test(render_io_test
  SOURCES png_io_test.cc mp4_writer_test.cc output_path_test.cc ${PROJECT_SOURCE_DIR}/render/lsan_suppressions.cc
  DEPS imapsim_render)
# The legend's content and layout need no GL context.
imapsim_test(render_legend_test
  SOURCES legend_test.cc
  DEPS imapsim_render)
# Real WOMD scenes with traffic lights ($IMAPSIM_DATA/womd/val).
imapsim_test(render_womd_test
  SOURCES womd_lights_render_test.cc ${PROJECT_SOURCE_DIR}/render/lsan_suppressions.cc
  DEPS imapsim_render imapsim_io)
imapsim_test(render_chart_test
  SOURCES line_chart_test.cc
  DEPS imapsim_render)
imapsim_test(render_bar_chart_test
  SOURCES bar_chart_test.cc
  DEPS imapsim_render)
