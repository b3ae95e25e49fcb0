headmotion_module(NAME render
  SOURCES ball_head.cc overlay.cc frame_layout.cc subprocess.cc video.cc plot.cc motion_plot.cc
  PUBLIC_DEPS headmotion::motion headmotion::prosody headmotion::audio
  PRIVATE_DEPS PkgConfig::CAIRO Threads::Threads
  PRECOMPILE <Eigen/Geometry>)
