# Validates feature definitions against the SiLA 2 schema with xmllint; fails on the first file
# that does not validate, and when there is no file at all (a wrong folder must not pass).
#   cmake -DSCHEMA=FeatureDefinition.xsd -DROOTS="dir;dir" -P validate_fdls.cmake
# Every *.sila.xml under ROOTS, globbed at test time so that a new FDL is covered without a configure.
find_program(XMLLINT xmllint REQUIRED)
set(files "")
foreach(root IN LISTS ROOTS)
  file(GLOB_RECURSE found ${root}/*.sila.xml)
  list(APPEND files ${found})
endforeach()
list(LENGTH files count)
if(count EQUAL 0)
  message(FATAL_ERROR "no feature definitions (*.sila.xml) under ${ROOTS}")
endif()
set(bad 0)
foreach(fdl IN LISTS files)
  execute_process(COMMAND ${XMLLINT} --noout --schema ${SCHEMA} ${fdl}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    # NOTICE is printed as is; the error modes re-wrap text to the terminal width, which splits a
    # long path and defeats a test that looks for it.
    message(NOTICE "does not validate: ${fdl}\n${err}")
    math(EXPR bad "${bad} + 1")
  endif()
endforeach()
if(bad GREATER 0)
  message(FATAL_ERROR "${bad} of ${count} feature definitions do not validate against ${SCHEMA}")
endif()
message(STATUS "${count} feature definitions validate against ${SCHEMA}")
