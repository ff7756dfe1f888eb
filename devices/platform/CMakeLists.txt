# Mobile platform engine: lab map, planner, EKF localization, motion execution, CAN, simulation.
labseq_add_library(labseq_platform STATIC
  geometry.cpp
  map.cpp
  expand.cpp
  planner.cpp
  random_map.cpp
  ekf.cpp
  virtual_can.cpp
  socket_can.cpp
  can_protocol.cpp
  gyro_sequence.cpp
  reflector_extraction.cpp
  scan_obstacles.cpp
  scan_scene.cpp
  sim_scanner.cpp
  sim.cpp
  motion.cpp
  mobile_platform.cpp
  dry_run.cpp
  svg.cpp
  sick_lms_telegram.cpp
  sick_lms.cpp
)
target_link_libraries(labseq_platform PUBLIC labseq_common Eigen3::Eigen Threads::Threads)
# The EKF's rank-2 covariance updates are the hot loop (budget: 40 us for 20 reflectors); -O2
# with GCC's very-cheap vectorizer cost model leaves them scalar.
set_source_files_properties(ekf.cpp PROPERTIES COMPILE_OPTIONS "-O3")
