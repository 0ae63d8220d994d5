# env/draw: a data-only description of a frame (no GL), so that env/ can expose render()
# through the FrameRenderer interface without linking OSMesa or FFmpeg.
imapsim_library(imapsim_draw
  SOURCES scene_drawing.cc frame_renderer.cc
  PUBLIC_DEPS imapsim_env_core)
