# Each device engine lives in its own folder with its own CMakeLists.txt.
foreach(engine arm platform camera lab)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${engine}/CMakeLists.txt)
    add_subdirectory(${engine})
  endif()
endforeach()
