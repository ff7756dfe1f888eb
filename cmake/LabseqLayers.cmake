# The layers of labseq, enforced at configure time (docs/CONVENTIONS.md draws them).
#
# A component is a set of source folders with a layer number. A file may include headers of its
# own component or of a component in a lower layer, and a component's library may link only
# libraries of lower layers: components in one layer are peers and do not depend on each other.
# Tests, benchmarks and fuzz harnesses sit above every layer and are not checked.
#
#   labseq_layer(NAME LEVEL TARGETS DIRS...)   declare a component (TARGETS may be "-" for none)
#   labseq_check_layers(ROOT)                  fail the configure on the first violations found
#
# Folders are matched by longest prefix, so `runtime/vm` can sit below `runtime`.

set_property(GLOBAL PROPERTY LABSEQ_LAYER_NAMES "")

function(labseq_layer name level targets)
  set_property(GLOBAL APPEND PROPERTY LABSEQ_LAYER_NAMES ${name})
  set_property(GLOBAL PROPERTY LABSEQ_LAYER_${name}_LEVEL ${level})
  set_property(GLOBAL PROPERTY LABSEQ_LAYER_${name}_TARGETS ${targets})
  set_property(GLOBAL PROPERTY LABSEQ_LAYER_${name}_DIRS ${ARGN})
endfunction()

# The component whose folder is the longest prefix of PATH (relative to the root), or "".
function(_labseq_component_of path out)
  get_property(names GLOBAL PROPERTY LABSEQ_LAYER_NAMES)
  set(best "")
  set(best_len 0)
  foreach(name IN LISTS names)
    get_property(dirs GLOBAL PROPERTY LABSEQ_LAYER_${name}_DIRS)
    foreach(dir IN LISTS dirs)
      string(LENGTH "${dir}/" len)
      string(SUBSTRING "${path}" 0 ${len} head)
      if(head STREQUAL "${dir}/" AND len GREATER best_len)
        set(best ${name})
        set(best_len ${len})
      endif()
    endforeach()
  endforeach()
  set(${out} "${best}" PARENT_SCOPE)
endfunction()

# Appends a message to VIOLATIONS (in the caller) if FROM may not depend on TO.
macro(_labseq_check_edge from to what)
  if(NOT "${to}" STREQUAL "" AND NOT "${to}" STREQUAL "${from}")
    get_property(_from_level GLOBAL PROPERTY LABSEQ_LAYER_${from}_LEVEL)
    get_property(_to_level GLOBAL PROPERTY LABSEQ_LAYER_${to}_LEVEL)
    if(NOT _to_level LESS _from_level)
      if(_to_level EQUAL _from_level)
        set(_why "peers in layer ${_from_level} do not depend on each other")
      else()
        set(_why "layer ${_to_level} is above layer ${_from_level}")
      endif()
      list(APPEND VIOLATIONS "${what}: ${from} must not depend on ${to} (${_why})")
    endif()
  endif()
endmacro()

function(labseq_check_layers root)
  get_property(names GLOBAL PROPERTY LABSEQ_LAYER_NAMES)
  set(VIOLATIONS "")
  # 1. What each component's library links.
  foreach(name IN LISTS names)
    get_property(targets GLOBAL PROPERTY LABSEQ_LAYER_${name}_TARGETS)
    foreach(target IN LISTS targets)
      if(target STREQUAL "-" OR NOT TARGET ${target})
        continue()
      endif()
      get_target_property(libs ${target} LINK_LIBRARIES)
      get_target_property(ilibs ${target} INTERFACE_LINK_LIBRARIES)
      foreach(lib IN LISTS libs ilibs)
        string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" lib "${lib}")
        foreach(other IN LISTS names)
          get_property(other_targets GLOBAL PROPERTY LABSEQ_LAYER_${other}_TARGETS)
          if(lib IN_LIST other_targets)
            _labseq_check_edge(${name} ${other} "${target} links ${lib}")
          endif()
        endforeach()
      endforeach()
    endforeach()
  endforeach()
  # 2. What each source file includes (quoted includes are project headers, from the one root).
  foreach(name IN LISTS names)
    get_property(dirs GLOBAL PROPERTY LABSEQ_LAYER_${name}_DIRS)
    foreach(dir IN LISTS dirs)
      file(GLOB_RECURSE files RELATIVE ${root} ${root}/${dir}/*.hpp ${root}/${dir}/*.cpp ${root}/${dir}/*.yy ${root}/${dir}/*.re)
      foreach(file IN LISTS files)
        _labseq_component_of(${file} owner)
        if(NOT owner STREQUAL name)
          continue()  # a sub-component's file, checked under its own name
        endif()
        # An edit that adds an include re-runs the configure, and with it this check.
        set_property(DIRECTORY ${root} APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${root}/${file})
        file(STRINGS ${root}/${file} lines REGEX "^[ \t]*#[ \t]*include[ \t]*\"")
        foreach(line IN LISTS lines)
          string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*\"([^\"]*)\".*" "\\1" header "${line}")
          _labseq_component_of(${header} target_component)
          _labseq_check_edge(${name} "${target_component}" "${file} includes ${header}")
        endforeach()
      endforeach()
    endforeach()
  endforeach()
  if(VIOLATIONS)
    list(JOIN VIOLATIONS "\n  " text)
    message(FATAL_ERROR "labseq layer check failed (docs/CONVENTIONS.md):\n  ${text}")
  endif()
endfunction()
