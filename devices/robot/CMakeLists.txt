# The robot's side of the one-Robot seam (docs/robot.md): the robot file that names, for each
# backend, the simulation or a driver. It never links the simulated lab (devices/lab): the check
# below fails the configure if it does, and test/devices/robot proves the check works.
find_package(nlohmann_json REQUIRED)
labseq_add_library(labseq_robot STATIC robot_file.cpp sample_tracker.cpp looks.cpp places.cpp robot.cpp drivers.cpp)
target_link_libraries(labseq_robot PUBLIC labseq_common labseq_builtins labseq_arm labseq_platform labseq_vision Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json)
