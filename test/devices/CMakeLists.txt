foreach(engine common arm platform vision robot lab)
  add_subdirectory(${engine})
endforeach()
