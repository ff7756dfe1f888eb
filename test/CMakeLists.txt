# Shared doctest main. Test folders mirror the source folders (test/lang tests lang/, test/devices/arm
# tests devices/arm, ...); test/bench, test/fuzz, test/install, test/docs and test/cmake hold the
# benchmarks, fuzz harnesses, the find_package consumer, the documentation's example host and the
# build's own checks.
add_library(labseq_doctest_main STATIC doctest_main.cpp)
target_link_libraries(labseq_doctest_main PUBLIC doctest::doctest)

foreach(area lang runtime devices cli editors docs fuzz install cmake sila)
  add_subdirectory(${area})
endforeach()
