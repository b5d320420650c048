add_executable(talon main.cc cli_util.cc planner_setup.cc robot_command.cc plan_command.cc
                     trajectory_json.cc bench_command.cc calibrate_command.cc
                     experiment_command.cc simulate_command.cc
                     learn_command.cc mpi_partition.cc)
target_link_libraries(talon PRIVATE talon::robot talon::traj talon::scene talon::opt talon::init talon::experiments talon::sim talon::learn talon::learn_torch
                      CLI11::CLI11 nlohmann_json::nlohmann_json MPI::MPI_CXX)
