# Vision engine: color similarity, region growing, model matching, cameras (real and simulated).
labseq_add_library(labseq_vision STATIC
  frame.cpp
  color_set.cpp
  regions.cpp
  lab_data.cpp
  sim_camera.cpp
  v4l2_camera.cpp
  model.cpp
  match.cpp
  engine.cpp
  look_worker.cpp
  center_model.cpp
  debug_pictures.cpp
  image_io.cpp
  png_file.cpp
  default_lab.cpp
  evaluation.cpp
)
target_link_libraries(labseq_vision PUBLIC labseq_common Eigen3::Eigen labseq_opencv Threads::Threads PRIVATE PNG::PNG)
