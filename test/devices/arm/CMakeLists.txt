labseq_add_test(labseq_test_arm SOURCES
  test_transform.cpp
  test_kinematics.cpp
  test_motion.cpp
  test_force.cpp
  test_stop.cpp
  test_alloc.cpp
  test_realtime.cpp
  test_plan_worker.cpp
  LIBS labseq_arm)
labseq_add_bench(bench_arm SOURCES ${CMAKE_SOURCE_DIR}/test/bench/bench_arm.cpp LIBS labseq_arm benchmark::benchmark)

# Optional anchor: the same IK figures for Orocos KDL, only if it is installed.
find_package(orocos_kdl QUIET)
if(orocos_kdl_FOUND)
  labseq_add_bench(bench_arm_kdl SOURCES ${CMAKE_SOURCE_DIR}/test/bench/bench_arm_kdl.cpp
                   LIBS labseq_arm ${orocos_kdl_LIBRARIES})
  if(TARGET bench_arm_kdl)
    target_include_directories(bench_arm_kdl SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  endif()
endif()
labseq_counts_allocations(test_alloc.cpp)
