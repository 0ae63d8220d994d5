# render/: headless OSMesa renderer, PNG and MP4 writers. Depends on env/ only (overlays are
# plain data in env/draw); GL, FFmpeg and libpng stay private to this target.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavcodec libavformat libavutil libswscale)
pkg_check_modules(LIBPNG REQUIRED IMPORTED_TARGET libpng)

imapsim_library(imapsim_render
  SOURCES bitmap_font.cc style.cc mesh_writer.cc signal_marker.cc legend.cc legend_mesh.cc
          frame_mesh.cc osmesa_renderer.cc png_io.cc mp4_writer.cc output_path.cc frame_outputs.cc
          line_chart.cc chart_drawing.cc bar_chart.cc
  PUBLIC_DEPS imapsim_draw
  PRIVATE_DEPS PkgConfig::OSMESA PkgConfig::FFMPEG PkgConfig::LIBPNG)
