foreach(engine common arm platform vision lab)
  add_subdirectory(${engine})
endforeach()
