# Consumer examples: a firmware project takes the flight runtime by
# add_subdirectory or by find_package(starcal) after `cmake --install`.
# Each way is proven by a ctest that configures, builds and runs the example.
foreach(mode subdir package)
  add_test(NAME consumer.${mode}
    COMMAND ${CMAKE_COMMAND} -DMODE=${mode} -DSTARCAL_SOURCE_DIR=${PROJECT_SOURCE_DIR}
            -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/${mode} -DGENERATOR=${CMAKE_GENERATOR}
            -DCXX=${CMAKE_CXX_COMPILER} -P ${CMAKE_CURRENT_SOURCE_DIR}/run-consumer.cmake)
  set_tests_properties(consumer.${mode} PROPERTIES TIMEOUT 300 LABELS consumer)
endforeach()
