# Proves one way of consuming the runtime (ctest driver, `cmake -P`):
#   -DMODE=subdir   configure + build tests/consumer/add_subdirectory against the source tree,
#                   with no starcal option set: its CMake cache must show that no ground
#                   or test dependency (Eigen, CLI11, nlohmann-json, GoogleTest, ...) was looked up
#   -DMODE=firmware the C firmware project tests/consumer/firmware, copied beside a
#                   link `starcal` -> the source tree (a submodule), its table exported by
#                   STARCAL_CLI, configured with toolchains/cortex-m7.cmake, built, the
#                   same cache check, and the image run under qemu-system-arm
#   -DMODE=package  build starcal with the ground code and tests off (and Eigen
#                   unfindable), `cmake --install` it into a temporary prefix, then
#                   configure + build tests/consumer/find_package against that prefix
# and run the consumer. Inputs: MODE, STARCAL_SOURCE_DIR, WORK_DIR, GENERATOR, CXX
# (firmware: also CC and STARCAL_CLI).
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

# A vendored starcal must not look for what only its ground code, tests or
# benchmarks need: none of their packages may appear in the consumer's cache.
function(expect_no_ground_or_test_packages build)
  file(STRINGS ${build}/CMakeCache.txt found
       REGEX "^(Eigen3|CLI11|nlohmann_json|GTest|GoogleTest|benchmark|OpenCV|Python3)_(DIR|FOUND|EXECUTABLE)")
  if(found)
    string(REPLACE ";" "\n  " found "${found}")
    message(FATAL_ERROR "the vendored build looked up ground/test packages (${build}/CMakeCache.txt):\n  ${found}")
  endif()
  file(STRINGS ${build}/CMakeCache.txt ground REGEX "^STARCAL_BUILD_(GROUND|TESTS|FIRMWARE_TESTS|BENCH):BOOL=ON")
  if(ground)
    message(FATAL_ERROR "vendored starcal turned on: ${ground}")
  endif()
endfunction()

file(REMOVE_RECURSE ${WORK_DIR})
set(common_args -G ${GENERATOR} -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_BUILD_TYPE=Release)
set(ex ${STARCAL_SOURCE_DIR}/tests/consumer)

if(MODE STREQUAL "subdir")
  run(${CMAKE_COMMAND} -S ${ex}/add_subdirectory -B ${WORK_DIR}/build ${common_args}
      -DSTARCAL_SOURCE_DIR=${STARCAL_SOURCE_DIR})
  expect_no_ground_or_test_packages(${WORK_DIR}/build)
elseif(MODE STREQUAL "firmware")
  foreach(v CC STARCAL_CLI)
    if(NOT DEFINED ${v})
      message(FATAL_ERROR "run-consumer.cmake: ${v} is not set")
    endif()
  endforeach()
  set(fw ${WORK_DIR}/fw)
  file(MAKE_DIRECTORY ${fw})
  file(COPY ${ex}/firmware/CMakeLists.txt ${ex}/firmware/main.c DESTINATION ${fw})
  file(CREATE_LINK ${STARCAL_SOURCE_DIR} ${fw}/starcal SYMBOLIC)
  # a real table file (the golden f32 table's bytes), exported as the README says
  run(${CC} -I${STARCAL_SOURCE_DIR}/tests/firmware/golden ${ex}/dump_table.c -o ${WORK_DIR}/dump_table)
  run(${WORK_DIR}/dump_table ${WORK_DIR}/table.bin)
  run(${STARCAL_CLI} export-c ${WORK_DIR}/table.bin --out ${fw}/calibration_table.h --source ${fw}/calibration_table.c
      --symbol calibration_table --section .calibration --align 32)
  run(${CMAKE_COMMAND} -S ${fw} -B ${WORK_DIR}/build -G ${GENERATOR} -DCMAKE_BUILD_TYPE=Release
      -DCMAKE_TOOLCHAIN_FILE=${STARCAL_SOURCE_DIR}/toolchains/cortex-m7.cmake)
  expect_no_ground_or_test_packages(${WORK_DIR}/build)
  run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
  run(sh ${STARCAL_SOURCE_DIR}/toolchains/qemu-semihost.sh mps2-an500 ${WORK_DIR}/build/firmware)
  message(STATUS "consumer (firmware) cross-built for cortex-m7 and ran under qemu-system-arm")
  return()
elseif(MODE STREQUAL "package")
  set(prefix ${WORK_DIR}/prefix)
  run(${CMAKE_COMMAND} -S ${STARCAL_SOURCE_DIR} -B ${WORK_DIR}/starcal-build ${common_args}
      -DCMAKE_DISABLE_FIND_PACKAGE_Eigen3=ON -DSTARCAL_BUILD_GROUND=OFF -DSTARCAL_BUILD_TESTS=OFF -DSTARCAL_BUILD_FIRMWARE_TESTS=OFF)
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
  run(${CMAKE_COMMAND} -S ${ex}/find_package -B ${WORK_DIR}/build ${common_args} -DCMAKE_DISABLE_FIND_PACKAGE_Eigen3=ON
      -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
else()
  message(FATAL_ERROR "MODE must be subdir, firmware or package, not '${MODE}'")
endif()
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run(${WORK_DIR}/build/consumer)
message(STATUS "consumer (${MODE}) built and ran")
