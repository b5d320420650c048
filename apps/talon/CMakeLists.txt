add_executable(talon main.cc cli_util.cc robot_command.cc plan_command.cc bench_command.cc
                     calibrate_command.cc config_command.cc experiment_command.cc
                     simulate_command.cc learn_command.cc critic_command.cc reproduce_command.cc
                     view_command.cc)
target_link_libraries(talon PRIVATE talon::planner talon::experiments talon::sim talon::learn
                      talon::train talon::critic talon::deploy talon::view CLI11::CLI11 nlohmann_json::nlohmann_json)
