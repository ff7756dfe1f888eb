labseq_add_test(labseq_test_vision
  SOURCES
    test_similarity.cpp
    test_regions.cpp
    test_lab_data.cpp
    test_model.cpp
    test_match.cpp
    test_engine.cpp
    test_classify.cpp
    test_sim_camera_pose.cpp
    test_accuracy.cpp
    test_debug_pictures.cpp
    test_image_io.cpp
    test_cameras.cpp
    test_look_worker.cpp
  LIBS labseq_vision)
labseq_add_bench(bench_vision SOURCES ${CMAKE_SOURCE_DIR}/test/bench/bench_vision.cpp LIBS labseq_vision benchmark::benchmark)
labseq_counts_allocations(${CMAKE_SOURCE_DIR}/test/bench/bench_vision.cpp)
