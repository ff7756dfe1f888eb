# Shared doctest main; every area has its own folder test/<area>/ with its own CMakeLists.txt.
add_library(labseq_doctest_main STATIC doctest_main.cpp)
target_link_libraries(labseq_doctest_main PUBLIC doctest::doctest)

file(GLOB area_lists RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
list(SORT area_lists)
foreach(list_file ${area_lists})
  get_filename_component(area ${list_file} DIRECTORY)
  add_subdirectory(${area})
endforeach()
