# The `starcal` command line: one cmd_<name>.cpp per subcommand.
add_executable(starcal
  cmd_apply.cpp
  cmd_demo.cpp
  cmd_export_c.cpp
  cmd_fit.cpp
  cmd_inspect.cpp
  cmd_simulate.cpp
  cmd_sky.cpp
  main.cpp)
target_link_libraries(starcal PRIVATE
  starcal_ground_sky starcal_ground_fit starcal_ground_sim starcal_ground_table
  starcal_ground_models starcal_ground_core starcal_ground_io starcal::flight CLI11::CLI11)
target_compile_options(starcal PRIVATE -Wall -Wextra)
install(TARGETS starcal RUNTIME DESTINATION bin)
