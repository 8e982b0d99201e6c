# The `starcal` command line: one cmd_<name>.cpp per subcommand, all listed in
# commands.cpp.
add_executable(starcal
  cmd_apply.cpp
  cmd_demo.cpp
  cmd_diff.cpp
  cmd_evaluate.cpp
  cmd_export_c.cpp
  cmd_fit.cpp
  cmd_inspect.cpp
  cmd_recalibrate.cpp
  cmd_simulate.cpp
  cmd_sky.cpp
  commands.cpp
  main.cpp)
target_link_libraries(starcal PRIVATE
  starcal_ground_recal starcal_ground_sky starcal_ground_fit starcal_ground_sim starcal_ground_table
  starcal_ground_models starcal_ground_core starcal_ground_io starcal::flight CLI11::CLI11)
target_compile_options(starcal PRIVATE ${STARCAL_LIBRARY_WARNINGS})
install(TARGETS starcal RUNTIME DESTINATION bin)
# The built tool stays at <build>/ground/starcal, where scripts and the
# README's commands find it, whichever folder its sources live in.
set_target_properties(starcal PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/ground)
