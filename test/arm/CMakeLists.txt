labseq_add_test(labseq_test_arm SOURCES
  test_transform.cpp
  test_kinematics.cpp
  test_motion.cpp
  test_force.cpp
  test_stop.cpp
  test_alloc.cpp
  test_realtime.cpp
  LIBS labseq_arm)
labseq_add_bench(bench_arm SOURCES ${CMAKE_SOURCE_DIR}/test/bench/bench_arm.cpp LIBS labseq_arm benchmark::benchmark)
