# Mobile platform engine: lab map, planner, EKF localization, motion execution, CAN, simulation.
add_library(labseq_platform STATIC
  geometry.cpp
  map.cpp
  expand.cpp
  planner.cpp
  random_map.cpp
)
target_include_directories(labseq_platform PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/devices>)
target_link_libraries(labseq_platform PUBLIC Eigen3::Eigen Threads::Threads)
labseq_target_defaults(labseq_platform)
