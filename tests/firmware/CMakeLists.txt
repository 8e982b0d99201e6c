# Firmware targets. Added from the top-level CMakeLists.txt when
# STARCAL_BUILD_FIRMWARE_TESTS is on.
#   bare metal (toolchains/cortex-m7.cmake, cortex-m3.cmake):
#     firmware.golden           golden-vector test image under qemu-system-arm
#     firmware.symbols.*        no heap / no unwinding symbols in the linked images
#     firmware.correction_image the printf-free correction image runs and exits 0
#     firmware.cost_probe       instructions per star / per table load on the
#                               emulated target -> <build>/target-cost.json
#     firmware.cost_json        that file has every key, with plausible figures,
#                               within the target's budget
#   every cross build:          size probe object + size.table (the README table is current)
#   host build:                 firmware.golden_up_to_date (regenerates golden/ and
#                               compares), firmware.golden_host (golden test natively)

set(STARCAL_FW_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(STARCAL_HAVE_GOLDEN FALSE)
if(EXISTS ${STARCAL_FW_DIR}/golden/stars_f64.h AND EXISTS ${PROJECT_SOURCE_DIR}/flight/include/starcal/flight/runtime.hpp)
  set(STARCAL_HAVE_GOLDEN TRUE)
endif()

# Which scalar kinds each target checks: M7 (DP FPU) all three; M3 (soft
# float) the fixed-point path, plus the first few float cases.
if(STARCAL_FIRMWARE_TARGET STREQUAL "cortex-m3")
  set(STARCAL_FW_KINDS STARCAL_GOLDEN_F64=0 STARCAL_GOLDEN_F32=1 STARCAL_GOLDEN_FIXED=1 STARCAL_GOLDEN_F32_LIMIT=16)
  set(STARCAL_PROBE_KINDS STARCAL_PROBE_F64=0 STARCAL_PROBE_F32=1 STARCAL_PROBE_FIXED=1)
  set(STARCAL_PROBE_ENTRIES fixed f32)
else()
  set(STARCAL_FW_KINDS STARCAL_GOLDEN_F64=1 STARCAL_GOLDEN_F32=1 STARCAL_GOLDEN_FIXED=1)
  set(STARCAL_PROBE_KINDS STARCAL_PROBE_F64=1 STARCAL_PROBE_F32=1 STARCAL_PROBE_FIXED=1)
  set(STARCAL_PROBE_ENTRIES f64 f32 fixed)
endif()

function(starcal_fw_executable name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE starcal::flight)
  target_include_directories(${name} PRIVATE ${STARCAL_FW_DIR})
  target_compile_definitions(${name} PRIVATE ${STARCAL_FW_KINDS})
  target_compile_options(${name} PRIVATE ${STARCAL_FLIGHT_WARNINGS} -ffp-contract=off)
endfunction()

if(STARCAL_HAVE_GOLDEN AND STARCAL_BARE_METAL)
  starcal_fw_executable(starcal_fw_golden golden_test.cpp)
  add_test(NAME firmware.golden COMMAND starcal_fw_golden)
  set_tests_properties(firmware.golden PROPERTIES
    PASS_REGULAR_EXPRESSION "[1-9][0-9]* passed, 0 failed" TIMEOUT 120)

  starcal_fw_executable(starcal_fw_symbols firmware_symbols.cpp)
  add_test(NAME firmware.correction_image COMMAND starcal_fw_symbols)
  set_tests_properties(firmware.correction_image PROPERTIES TIMEOUT 60)

  add_executable(starcal_fw_symbols_negative symbols_negative.cpp)
  foreach(img starcal_fw_symbols starcal_fw_golden starcal_fw_symbols_negative)
    add_test(NAME firmware.symbols.${img}
      COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DIMAGE=$<TARGET_FILE:${img}>
              -P ${STARCAL_FW_DIR}/check-symbols.cmake)
  endforeach()
  # the negative control must fail: the check really sees malloc/free
  set_tests_properties(firmware.symbols.starcal_fw_symbols_negative PROPERTIES WILL_FAIL TRUE)
endif()

if(STARCAL_HAVE_GOLDEN AND STARCAL_BARE_METAL)
  # Instructions per star and per table load on the emulated target
  # (cost_probe.cpp under qemu-system-arm -icount shift=0), written to
  # <build>/target-cost.json; toolchains/cost-table.sh puts both targets'
  # figures into the README. Every scalar kind on both targets (f64 and f32
  # are soft float on the Cortex-M3).
  set(STARCAL_COST_KINDS f64 f32 fixed)
  add_executable(starcal_fw_cost_probe cost_probe.cpp)
  target_link_libraries(starcal_fw_cost_probe PRIVATE starcal::flight)
  target_include_directories(starcal_fw_cost_probe PRIVATE ${STARCAL_FW_DIR})
  target_compile_definitions(starcal_fw_cost_probe PRIVATE STARCAL_COST_F64=1 STARCAL_COST_F32=1 STARCAL_COST_FIXED=1)
  target_compile_options(starcal_fw_cost_probe PRIVATE ${STARCAL_FLIGHT_WARNINGS} -ffp-contract=off)
  add_test(NAME firmware.cost_probe
    COMMAND ${CMAKE_COMMAND} -DRUNNER=${PROJECT_SOURCE_DIR}/toolchains/qemu-icount.sh
            -DMACHINE=${STARCAL_QEMU_MACHINE} -DIMAGE=$<TARGET_FILE:starcal_fw_cost_probe>
            -DTARGET=${STARCAL_FIRMWARE_TARGET} "-DKINDS=${STARCAL_COST_KINDS}"
            -DOUT=${CMAKE_BINARY_DIR}/target-cost.json -P ${STARCAL_FW_DIR}/target-cost.cmake)
  set_tests_properties(firmware.cost_probe PROPERTIES TIMEOUT 180 FIXTURES_SETUP target_cost)
  # Budgets: without an FPU, fixed point must cost at most a quarter of
  # (soft) float per star; with one, float at most 250 instructions.
  if(STARCAL_FIRMWARE_TARGET STREQUAL "cortex-m3")
    set(budget -DMAX_FIXED_PER_F32=25)
  else()
    set(budget -DMAX_F32_PER_STAR=250)
  endif()
  add_test(NAME firmware.cost_json
    COMMAND ${CMAKE_COMMAND} -DFILE=${CMAKE_BINARY_DIR}/target-cost.json "-DKINDS=${STARCAL_COST_KINDS}"
            ${budget} -P ${STARCAL_FW_DIR}/check-target-cost.cmake)
  set_tests_properties(firmware.cost_json PROPERTIES FIXTURES_REQUIRED target_cost)
endif()

if(STARCAL_HAVE_GOLDEN AND CMAKE_CROSSCOMPILING)
  # Size / stack probe, measured by toolchains/size-table.sh.
  add_library(starcal_size_probe OBJECT size_probe.cpp)
  target_link_libraries(starcal_size_probe PRIVATE starcal::flight)
  target_compile_definitions(starcal_size_probe PRIVATE ${STARCAL_PROBE_KINDS})
  target_compile_options(starcal_size_probe PRIVATE ${STARCAL_FLIGHT_WARNINGS} -ffp-contract=off
                         -Os -ffunction-sections -fstack-usage -fcallgraph-info=su)
  set(entries "")
  foreach(k IN LISTS STARCAL_PROBE_ENTRIES)
    foreach(w correct batch frame load verify)
      string(APPEND entries " starcal_probe_${w}_${k}")
    endforeach()
  endforeach()
  if(STARCAL_FIRMWARE_TARGET)
    set(label ${STARCAL_FIRMWARE_TARGET})
  else()
    set(label "${CMAKE_SYSTEM_PROCESSOR} Linux")
  endif()
  file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/size-probe.manifest CONTENT
"target=${label}
nm=${CMAKE_NM}
object=$<TARGET_OBJECTS:starcal_size_probe>
entries=${entries}
")
  add_custom_target(starcal_size_probe_all ALL DEPENDS starcal_size_probe)
  # Checks that the README's rows for this target are current; it never
  # writes the README (the generator is the command `sh toolchains/size-table.sh`).
  get_filename_component(preset_name ${CMAKE_BINARY_DIR} NAME)
  add_test(NAME size.table
    COMMAND sh ${PROJECT_SOURCE_DIR}/toolchains/size-table.sh --check ${preset_name} ${CMAKE_BINARY_DIR}/..)
  set_tests_properties(size.table PROPERTIES TIMEOUT 60)
endif()

if(STARCAL_HAVE_GOLDEN AND NOT CMAKE_CROSSCOMPILING)
  # The golden test natively (the same checks as the firmware, all kinds).
  add_executable(starcal_fw_golden_host golden_test.cpp)
  target_link_libraries(starcal_fw_golden_host PRIVATE starcal::flight)
  target_include_directories(starcal_fw_golden_host PRIVATE ${STARCAL_FW_DIR})
  target_compile_definitions(starcal_fw_golden_host PRIVATE
    STARCAL_GOLDEN_F64=1 STARCAL_GOLDEN_F32=1 STARCAL_GOLDEN_FIXED=1)
  target_compile_options(starcal_fw_golden_host PRIVATE ${STARCAL_FLIGHT_WARNINGS} -ffp-contract=off)
  add_test(NAME firmware.golden_host COMMAND starcal_fw_golden_host)
  set_tests_properties(firmware.golden_host PROPERTIES PASS_REGULAR_EXPRESSION "[1-9][0-9]* passed, 0 failed")
endif()

if(TARGET starcal AND NOT CMAKE_CROSSCOMPILING)
  # The committed golden data cannot go stale: regenerate with the host tools
  # and compare byte for byte.
  add_test(NAME firmware.golden_up_to_date
    COMMAND sh ${STARCAL_FW_DIR}/make-golden.sh $<TARGET_FILE:starcal> ${CMAKE_CURRENT_BINARY_DIR}/golden
               --check ${STARCAL_FW_DIR}/golden)
  set_tests_properties(firmware.golden_up_to_date PROPERTIES TIMEOUT 300)
endif()

# The C interface: its checks, a pure-C firmware image and a placed table.
include(${CMAKE_CURRENT_SOURCE_DIR}/c_api.cmake)
