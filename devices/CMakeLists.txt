# The device layer: common vocabulary, the engines, the robot (its file and backends), and the
# simulated lab that composes them.
add_subdirectory(common)
add_subdirectory(arm)
add_subdirectory(platform)
add_subdirectory(vision)
add_subdirectory(robot)
add_subdirectory(lab)
