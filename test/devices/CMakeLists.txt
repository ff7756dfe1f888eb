foreach(engine common arm platform vision robot lab drivers)
  add_subdirectory(${engine})
endforeach()
