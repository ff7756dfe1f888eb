# The simulated lab: a builtins::Robot over the arm, platform and vision engines on simulated
# time, the lab's devices with their physical checks, the inventory, and the dry-run driver
# (docs/lab.md).
find_package(nlohmann_json REQUIRED)
labseq_add_library(labseq_lab STATIC
  quantity.cpp
  inventory.cpp
  robot_setup.cpp
  sim_barcode_scanner.cpp
  sim_lab_devices.cpp
  sim_tool_camera.cpp
  sim_lab.cpp
  sim_robot.cpp
  world.cpp
  report.cpp
  report_pictures.cpp
)
target_link_libraries(labseq_lab PUBLIC labseq_common labseq_builtins labseq_runtime labseq_arm labseq_platform labseq_vision labseq_robot
                      PRIVATE nlohmann_json::nlohmann_json)
