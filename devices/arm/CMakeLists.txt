# The arm engine: PA-10 kinematics, motion planning with up-front validation, force control,
# the control step (shared by the 1 kHz realtime thread and the simulated-time dry run) and a
# simulated arm / force sensor / gripper backend.
labseq_add_library(labseq_arm STATIC
  transform.cpp
  pa10_model.cpp
  kinematics.cpp
  ik.cpp
  profile.cpp
  path.cpp
  planner.cpp
  sim_backend.cpp
  plan_worker.cpp
  controller.cpp
  realtime_loop.cpp
  ati_netft.cpp
  modbus_gripper.cpp
)
target_link_libraries(labseq_arm PUBLIC labseq_common Eigen3::Eigen Threads::Threads)
# The gripper driver speaks Modbus through Debian's libmodbus; nothing else links it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBMODBUS REQUIRED IMPORTED_TARGET GLOBAL libmodbus)
target_link_libraries(labseq_arm PRIVATE PkgConfig::LIBMODBUS)
