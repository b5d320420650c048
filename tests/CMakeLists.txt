include(GoogleTest)

add_library(talon_test_support STATIC support/finite_difference.cc support/temp_dir.cc
            support/cli_run.cc)
target_include_directories(talon_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(talon_test_support PUBLIC talon::core GTest::gtest)
# The CLI-run helper needs the program's path (the CLI tests depend on the talon target).
target_compile_definitions(talon_test_support PRIVATE TALON_BINARY="$<TARGET_FILE:talon>")

talon_test(core core/config_test.cc LIBS talon::core)
talon_test(core core/rng_test.cc LIBS talon::core)
talon_test(robot robot/robot_params_test.cc LIBS talon::robot)
talon_test(robot robot/delta_arm_test.cc LIBS talon::robot)
talon_test(robot robot/flatness_test.cc LIBS talon::robot)
talon_test(robot robot/end_effector_test.cc LIBS talon::robot)
talon_test(traj traj/banded_lu_test.cc LIBS talon::traj)
talon_test(traj traj/minco_test.cc LIBS talon::traj)
talon_test(traj traj/duration_map_test.cc LIBS talon::traj)

talon_test(apps apps/cli_test.cc LIBS talon::core talon::learn talon::planner)
add_dependencies(apps_cli_test talon)
talon_test(apps apps/hostile_input_test.cc LIBS talon::core talon::learn talon::planner)
add_dependencies(apps_hostile_input_test talon)

talon_test(scene scene/primitives_test.cc LIBS talon::scene)
talon_test(scene scene/scene_test.cc LIBS talon::scene)
talon_test(opt opt/problem_test.cc LIBS talon::opt talon::init)
talon_test(opt opt/optimizer_test.cc LIBS talon::opt talon::init)
talon_test(init init/heuristic_test.cc LIBS talon::init)

talon_test(sim sim/controller_test.cc LIBS talon::sim)
talon_test(sim sim/simulator_test.cc LIBS talon::sim talon::opt talon::init)

talon_test(learn learn/learn_test.cc LIBS talon::learn talon::train)
talon_test(train train/evolution_test.cc LIBS talon::train)
talon_test(train train/critic_trainer_test.cc LIBS talon::train talon::critic)
talon_test(core core/schema_test.cc LIBS talon::core talon::robot talon::opt talon::init talon::sim talon::train
           talon::critic)
talon_test(planner planner/pipeline_test.cc LIBS talon::planner)
talon_test(planner planner/trajectory_file_test.cc LIBS talon::planner)
talon_test(critic critic/critic_test.cc LIBS talon::critic talon::planner)
talon_test(experiments experiments/critic_labels_test.cc LIBS talon::experiments)
talon_test(experiments experiments/grasp_cost_test.cc LIBS talon::experiments)
talon_test(experiments experiments/consistency_test.cc LIBS talon::experiments)
talon_test(apps apps/critic_cli_test.cc LIBS talon::core talon::experiments)
add_dependencies(apps_critic_cli_test talon)
talon_test(apps apps/reproduce_cli_test.cc LIBS talon::core)
add_dependencies(apps_reproduce_cli_test talon)
talon_test(deploy deploy/deployed_planner_test.cc LIBS talon::deploy)
