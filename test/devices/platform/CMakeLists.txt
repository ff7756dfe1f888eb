labseq_add_test(labseq_test_platform
  SOURCES
    test_map.cpp
    test_planner.cpp
    test_ekf.cpp
    test_can.cpp
    test_motion.cpp
    test_alloc.cpp
    test_svg.cpp
    test_sim_scanner.cpp
    test_normal_noise.cpp
    test_reflector_extraction.cpp
    test_scan_obstacles.cpp
    test_gyro.cpp
  LIBS labseq_platform)
labseq_add_bench(bench_platform SOURCES ${CMAKE_SOURCE_DIR}/test/bench/bench_platform.cpp LIBS labseq_platform benchmark::benchmark)

# Optional anchor against OMPL's sampling planners (Debian libompl-dev); never required.
find_package(ompl QUIET)
if(OMPL_FOUND)
  # OMPL_LIBRARIES also names Boost -dev libraries that libompl-dev does not pull in; libompl.so
  # alone links (its own dependencies are resolved at run time).
  find_library(OMPL_CORE_LIBRARY NAMES ompl PATHS ${OMPL_LIBRARY_DIR} NO_DEFAULT_PATH)
  labseq_add_bench(bench_platform_ompl SOURCES ${CMAKE_SOURCE_DIR}/test/bench/bench_platform_ompl.cpp
                   LIBS labseq_platform ${OMPL_CORE_LIBRARY})
  if(TARGET bench_platform_ompl)
    target_include_directories(bench_platform_ompl SYSTEM PRIVATE ${OMPL_INCLUDE_DIR})
  endif()
endif()

# Optional anchor for the EKF figure against MRPT's CRangeBearingKFSLAM2D (Debian
# libmrpt-slam-dev, ~90 packages; not in .ci/deps); never required. MRPT 2.x exports imported
# targets (mrpt::slam, ...), whose include directories are SYSTEM for us.
if(LABSEQ_BENCH)
  find_package(MRPT QUIET COMPONENTS slam)
  if(MRPT_FOUND AND TARGET mrpt::slam)
    labseq_add_bench(bench_platform_mrpt SOURCES ${CMAKE_SOURCE_DIR}/test/bench/bench_platform_mrpt.cpp
                     LIBS labseq_platform mrpt::slam benchmark::benchmark)
  endif()
endif()
labseq_counts_allocations(test_alloc.cpp)
labseq_add_bench(bench_scan SOURCES ${CMAKE_SOURCE_DIR}/test/bench/bench_scan.cpp LIBS labseq_platform benchmark::benchmark)
