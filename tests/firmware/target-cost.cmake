cmake_minimum_required(VERSION 3.25)
# Runs the cost probe firmware (cost_probe.cpp) on the emulated target with
# instruction counting and writes what it printed as JSON.
#   cmake -DRUNNER=<qemu-icount.sh> -DMACHINE=<mps2-...> -DIMAGE=<elf>
#         -DTARGET=<label> -DKINDS="f64;f32;fixed" -DOUT=<target-cost.json>
#         -P target-cost.cmake
# The probe prints `cost <key> <instructions x 10>` per figure; every key of
# instructions_per_star.{f64,f32,fixed} and load_instructions.{f64,f32,fixed}
# is written, a kind not in KINDS as null with a note saying it is not built;
# load_stages.<stage>.<kind> (where a load goes) as the probe printed them.
# Fails (and writes nothing) if the probe fails or a built kind is missing.
foreach(v RUNNER MACHINE IMAGE TARGET OUT)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "target-cost.cmake: -D${v}=... is required")
  endif()
endforeach()
execute_process(COMMAND sh ${RUNNER} ${MACHINE} ${IMAGE}
  OUTPUT_VARIABLE log ERROR_VARIABLE err RESULT_VARIABLE rc)
message("${log}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "target-cost.cmake: the cost probe ${IMAGE} exited with ${rc} on ${MACHINE}")
endif()

# tenths -> "123.4"
function(tenths_to_decimal t out)
  math(EXPR whole "${t} / 10")
  math(EXPR frac "${t} % 10")
  set(${out} "${whole}.${frac}" PARENT_SCOPE)
endfunction()

set(notes "")
foreach(group instructions_per_star load_instructions)
  set(body "")
  foreach(kind f64 f32 fixed)
    if(kind IN_LIST KINDS)
      if(NOT log MATCHES "cost ${group}\\.${kind} (-?[0-9]+)")
        message(FATAL_ERROR "target-cost.cmake: the probe printed no ${group}.${kind}")
      endif()
      tenths_to_decimal(${CMAKE_MATCH_1} val)
    else()
      set(val "null")
      if(NOT notes MATCHES "${kind}")
        string(APPEND notes "\"${kind} is not built for this target\", ")
      endif()
    endif()
    string(APPEND body "    \"${kind}\": ${val},\n")
  endforeach()
  string(REGEX REPLACE ",\n$" "\n" body "${body}")
  set(json_${group} "${body}")
endforeach()
string(REGEX REPLACE ", $" "" notes "${notes}")
# Where a load goes (cost_probe.cpp's stages, each run alone): null where
# the probe printed none.
set(json_stages "")
foreach(stage fields geometry plausibility grid crc)
  set(body "")
  foreach(kind f64 f32 fixed)
    set(val "null")
    if(kind IN_LIST KINDS AND log MATCHES "cost load_stage\\.${stage}\\.${kind} (-?[0-9]+)")
      tenths_to_decimal(${CMAKE_MATCH_1} val)
    endif()
    string(APPEND body "\"${kind}\": ${val}, ")
  endforeach()
  string(REGEX REPLACE ", $" "" body "${body}")
  string(APPEND json_stages "    \"${stage}\": {${body}},\n")
endforeach()
string(REGEX REPLACE ",\n$" "\n" json_stages "${json_stages}")
file(WRITE ${OUT} "{
  \"target\": \"${TARGET}\",
  \"machine\": \"qemu-system-arm -M ${MACHINE} -icount shift=0\",
  \"method\": \"SysTick ticks x 40 instructions, minus the same loop calling an empty function; per star: one correct_star() call per star over the golden centroids; load: load_and_activate() + verify() of the golden 10 x 10 table, store capacity 10 x 10\",
  \"instructions_per_star\": {
${json_instructions_per_star}  },
  \"load_instructions\": {
${json_load_instructions}  },
  \"load_stages\": {
${json_stages}  },
  \"notes\": [${notes}]
}
")
message("target-cost.cmake: wrote ${OUT}")
