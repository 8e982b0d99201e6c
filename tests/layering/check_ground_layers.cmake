# Checks that ground/ keeps its one-way dependency order (docs/design.md):
#  1. every folder of ground/ is a known layer;
#  2. a file in ground/<layer>/ includes starcal/ground/<other>/... headers only
#     of layers below it, and no header outside a layer folder;
#  3. a layer that includes another layer's headers links its library, and no
#     ground library links one above it (the link graph written at configure time).
#
#   cmake -DGROUND_DIR=<src>/ground -DLINKS_FILE=<build>/ground_links.cmake -P check_ground_layers.cmake

cmake_minimum_required(VERSION 3.25)

# The order, lowest first: what each layer may use.
set(layers io core models sim table fit sky recal app)
set(allowed_io "")
set(allowed_core io)
set(allowed_models core io)
set(allowed_sim core io)
set(allowed_table models core io)
set(allowed_fit table models core io)
set(allowed_sky fit sim table models core io)
set(allowed_recal sky fit sim table models core io)
set(allowed_app recal sky fit sim table models core io)

set(errors "")

file(GLOB entries RELATIVE ${GROUND_DIR} ${GROUND_DIR}/*)
foreach(e ${entries})
  if(IS_DIRECTORY ${GROUND_DIR}/${e} AND NOT e IN_LIST layers)
    list(APPEND errors "ground/${e}/ is not a layer: add it to the order in ${CMAKE_CURRENT_LIST_FILE}")
  endif()
endforeach()

foreach(layer ${layers})
  set(used_${layer} "")
  file(GLOB_RECURSE files ${GROUND_DIR}/${layer}/*.hpp ${GROUND_DIR}/${layer}/*.cpp ${GROUND_DIR}/${layer}/*.h)
  foreach(f ${files})
    file(STRINGS ${f} includes REGEX "^[ \t]*#[ \t]*include[ \t]*[\"<]starcal/ground/")
    file(RELATIVE_PATH rel ${GROUND_DIR}/.. ${f})
    foreach(inc ${includes})
      string(REGEX REPLACE "^[^\"<]*[\"<]starcal/ground/([^\">]*)[\">].*$" "\\1" target "${inc}")
      if(NOT target MATCHES "^([a-z_]+)/")
        list(APPEND errors "${rel}: includes starcal/ground/${target}, which is in no layer")
        continue()
      endif()
      set(other ${CMAKE_MATCH_1})
      if(other STREQUAL layer)
        continue()
      endif()
      if(NOT other IN_LIST allowed_${layer})
        list(APPEND errors "${rel}: ${layer} must not include starcal/ground/${target} (${other} is not below ${layer})")
      else()
        list(APPEND used_${layer} ${other})
      endif()
    endforeach()
  endforeach()
endforeach()

# starcal_links_<layer>: the direct link libraries of each layer's target.
include(${LINKS_FILE})
foreach(layer ${layers})
  set(linked "")
  foreach(lib ${starcal_links_${layer}})
    if(lib MATCHES "^(starcal::ground_|starcal_ground_)([a-z_]+)$")
      list(APPEND linked ${CMAKE_MATCH_2})
      if(NOT CMAKE_MATCH_2 IN_LIST allowed_${layer})
        list(APPEND errors "the ${layer} library links ${lib}, which is not below it")
      endif()
    elseif(lib MATCHES "^(starcal::ground|starcal_ground)$")
      list(APPEND errors "the ${layer} library links the whole ground (${lib})")
    endif()
  endforeach()
  list(REMOVE_DUPLICATES used_${layer})
  foreach(other ${used_${layer}})
    if(NOT other IN_LIST linked)
      list(APPEND errors "${layer} includes ${other} headers but does not link starcal_ground_${other}")
    endif()
  endforeach()
endforeach()

if(errors)
  list(JOIN errors "\n  " text)
  message(FATAL_ERROR "ground/ dependency order broken:\n  ${text}")
endif()
message(STATUS "ground/ layers in order: ${layers}")
