labseq_add_test(labseq_test_robot SOURCES test_robot_file.cpp test_sample_tracker.cpp test_looks.cpp test_robot.cpp LIBS labseq_robot nlohmann_json::nlohmann_json)

# The host side cannot reach simulation truth: labseq_robot's whole link closure (what it links,
# and what those link, transitively) must not hold the simulated lab. The closure is taken here,
# at configure time, from the targets' link properties; link_check.cmake checks it and proves on
# a closure with the lab in it that the check would fail.
function(labseq_link_closure target out)
  set(seen "")
  set(todo ${target})
  while(todo)
    list(POP_FRONT todo t)
    string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" t "${t}")
    if(t IN_LIST seen OR NOT TARGET ${t})
      continue()
    endif()
    list(APPEND seen ${t})
    get_target_property(type ${t} TYPE)
    set(props INTERFACE_LINK_LIBRARIES)
    if(NOT type STREQUAL "INTERFACE_LIBRARY")
      list(APPEND props LINK_LIBRARIES)
    endif()
    foreach(p IN LISTS props)
      get_target_property(libs ${t} ${p})
      if(libs)
        list(APPEND todo ${libs})
      endif()
    endforeach()
  endwhile()
  set(${out} "${seen}" PARENT_SCOPE)
endfunction()

labseq_link_closure(labseq_robot robot_closure)
string(REPLACE ";" "," robot_closure_text "${robot_closure}")
add_test(NAME robot_does_not_link_the_lab
         COMMAND ${CMAKE_COMMAND} "-DCLOSURE=${robot_closure_text}" -DFORBIDDEN=labseq_lab -P ${CMAKE_CURRENT_SOURCE_DIR}/link_check.cmake)
