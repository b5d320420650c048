add_executable(talon main.cc cli_util.cc plan_commands.cc learn_commands.cc study_commands.cc
                     settings_commands.cc
                     mission_commands.cc moving_commands.cc)
target_link_libraries(talon PRIVATE talon::planner talon::experiments talon::sim talon::learn
                      talon::train talon::critic talon::deploy talon::view talon::mission CLI11::CLI11
                      nlohmann_json::nlohmann_json)
