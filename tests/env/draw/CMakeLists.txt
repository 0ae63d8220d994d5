imapsim_test(env_draw_test
  SOURCES scene_drawing_test.cc
  DEPS imapsim_draw)
