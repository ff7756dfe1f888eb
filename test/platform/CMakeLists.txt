labseq_add_test(labseq_test_platform
  SOURCES
    test_map.cpp
    test_planner.cpp
    test_ekf.cpp
    test_can.cpp
    test_motion.cpp
    test_alloc.cpp
    test_svg.cpp
  LIBS labseq_platform)
labseq_add_bench(bench_platform SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/../bench/bench_platform.cpp LIBS labseq_platform benchmark::benchmark)
