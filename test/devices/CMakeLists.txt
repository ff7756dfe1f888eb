foreach(engine arm platform vision lab)
  add_subdirectory(${engine})
endforeach()
