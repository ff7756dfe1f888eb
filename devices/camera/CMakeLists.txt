# Vision engine: color similarity, region growing, model matching, cameras (real and simulated).
add_library(labseq_vision STATIC
  frame.cpp
  color_set.cpp
  regions.cpp
  lab_data.cpp
  sim_camera.cpp
  v4l2_camera.cpp
  model.cpp
  match.cpp
  engine.cpp
  center_model.cpp
  debug_pictures.cpp
  image_io.cpp
  png_file.cpp
  default_lab.cpp
  evaluation.cpp
)
target_include_directories(labseq_vision PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(labseq_vision PUBLIC Eigen3::Eigen labseq_opencv PNG::PNG)
labseq_target_defaults(labseq_vision)
