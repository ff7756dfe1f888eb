# Each device engine lives in its own folder with its own CMakeLists.txt.
# LABSEQ_SKIP_ENGINES (a list) leaves some out of a developer's build while they are being written.
foreach(engine arm platform camera lab)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${engine}/CMakeLists.txt AND NOT engine IN_LIST LABSEQ_SKIP_ENGINES)
    add_subdirectory(${engine})
  endif()
endforeach()
