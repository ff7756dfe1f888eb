foreach(engine common arm platform vision lab drivers)
  add_subdirectory(${engine})
endforeach()
