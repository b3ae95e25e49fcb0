headmotion_module(NAME render
  SOURCES cairo_library.cc ball_head.cc overlay.cc frame_layout.cc subprocess.cc video.cc plot.cc motion_plot.cc
  PUBLIC_DEPS headmotion::motion headmotion::prosody headmotion::audio
  PRIVATE_DEPS Threads::Threads
  PRECOMPILE <Eigen/Geometry>)
headmotion_system_library(headmotion_render CAIRO SONAME)
