foreach(engine arm platform vision lab)
  add_subdirectory(${engine})
endforeach()
include(${CMAKE_CURRENT_SOURCE_DIR}/common/result.cmake)
