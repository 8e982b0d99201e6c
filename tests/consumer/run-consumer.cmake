# Proves one way of consuming the runtime (ctest driver, `cmake -P`):
#   -DMODE=subdir   configure + build tests/consumer/add_subdirectory against the source tree
#   -DMODE=package  build starcal with the ground code and tests off (and Eigen
#                   unfindable), `cmake --install` it into a temporary prefix, then
#                   configure + build tests/consumer/find_package against that prefix
# and run the consumer. Inputs: MODE, STARCAL_SOURCE_DIR, WORK_DIR, GENERATOR, CXX.
cmake_minimum_required(VERSION 3.25)
foreach(v MODE STARCAL_SOURCE_DIR WORK_DIR GENERATOR CXX)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "run-consumer.cmake: ${v} is not set")
  endif()
endforeach()

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    string(REPLACE ";" " " cmd "${ARGN}")
    message(FATAL_ERROR "failed (${rc}): ${cmd}")
  endif()
endfunction()

file(REMOVE_RECURSE ${WORK_DIR})
set(common_args -G ${GENERATOR} -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_BUILD_TYPE=Release
    -DCMAKE_DISABLE_FIND_PACKAGE_Eigen3=ON)
set(ex ${STARCAL_SOURCE_DIR}/tests/consumer)

if(MODE STREQUAL "subdir")
  run(${CMAKE_COMMAND} -S ${ex}/add_subdirectory -B ${WORK_DIR}/build ${common_args}
      -DSTARCAL_SOURCE_DIR=${STARCAL_SOURCE_DIR})
elseif(MODE STREQUAL "package")
  set(prefix ${WORK_DIR}/prefix)
  run(${CMAKE_COMMAND} -S ${STARCAL_SOURCE_DIR} -B ${WORK_DIR}/starcal-build ${common_args}
      -DSTARCAL_BUILD_GROUND=OFF -DSTARCAL_BUILD_TESTS=OFF -DSTARCAL_BUILD_FIRMWARE_TESTS=OFF)
  run(${CMAKE_COMMAND} --build ${WORK_DIR}/starcal-build)
  run(${CMAKE_COMMAND} --install ${WORK_DIR}/starcal-build --prefix ${prefix})
  # What was installed: the runtime's headers and the package files, nothing of ground/.
  foreach(f include/starcal/flight include/starcal/common
            lib/cmake/starcal/starcalConfig.cmake lib/cmake/starcal/starcalConfigVersion.cmake
            lib/cmake/starcal/starcalTargets.cmake)
    if(NOT EXISTS ${prefix}/${f})
      message(FATAL_ERROR "not installed: ${prefix}/${f}")
    endif()
  endforeach()
  if(EXISTS ${prefix}/include/starcal/ground OR EXISTS ${prefix}/bin)
    message(FATAL_ERROR "ground code was installed into ${prefix}")
  endif()
  file(READ ${prefix}/lib/cmake/starcal/starcalTargets.cmake targets)
  if(targets MATCHES "Eigen|starcal_ground")
    message(FATAL_ERROR "starcalTargets.cmake mentions Eigen or the ground library")
  endif()
  run(${CMAKE_COMMAND} -S ${ex}/find_package -B ${WORK_DIR}/build ${common_args}
      -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
else()
  message(FATAL_ERROR "MODE must be subdir or package, not '${MODE}'")
endif()
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run(${WORK_DIR}/build/consumer)
message(STATUS "consumer (${MODE}) built and ran")
