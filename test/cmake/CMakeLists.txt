# The build's own checks: the layer check (cmake/LabseqLayers.cmake) must pass a clean tree and
# fail the configure on each kind of violation, naming it.
add_test(NAME cmake_layer_check
         COMMAND ${CMAKE_COMMAND} -DLABSEQ_CMAKE_DIR=${PROJECT_SOURCE_DIR}/cmake -DWORK=${CMAKE_CURRENT_BINARY_DIR}/layers
                 -DGENERATOR=${CMAKE_GENERATOR} -P ${CMAKE_CURRENT_SOURCE_DIR}/layer_check.cmake)
