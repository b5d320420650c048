add_executable(talon main.cc cli_util.cc robot_command.cc)
target_link_libraries(talon PRIVATE talon::robot talon::traj CLI11::CLI11 nlohmann_json::nlohmann_json)
