include(GoogleTest)

add_library(talon_test_support STATIC support/finite_difference.cc support/temp_dir.cc
            support/cli_run.cc)
target_include_directories(talon_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(talon_test_support PUBLIC talon::core GTest::gtest)
# The CLI-run helper needs the program's path (the CLI tests depend on the talon target).
target_compile_definitions(talon_test_support PRIVATE TALON_BINARY="$<TARGET_FILE:talon>")

talon_test(core core/config_test.cc LIBS talon::core)
talon_test(core core/rng_test.cc LIBS talon::core)
talon_test(core core/statistics_test.cc LIBS talon::core)
talon_test(robot robot/robot_params_test.cc LIBS talon::robot)
talon_test(robot robot/delta_arm_test.cc LIBS talon::robot)
talon_test(robot robot/flatness_test.cc LIBS talon::robot)
talon_test(robot robot/end_effector_test.cc LIBS talon::robot)
talon_test(traj traj/banded_lu_test.cc LIBS talon::traj)
talon_test(traj traj/minco_test.cc LIBS talon::traj)
talon_test(traj traj/duration_map_test.cc LIBS talon::traj)

talon_test(apps apps/cli_test.cc LIBS talon::core talon::learn talon::planner LABELS cli)
add_dependencies(apps_cli_test talon)
talon_test(apps apps/hostile_input_test.cc LIBS talon::core talon::learn talon::planner
           LABELS cli)
add_dependencies(apps_hostile_input_test talon)

talon_test(scene scene/primitives_test.cc LIBS talon::scene)
talon_test(scene scene/scene_test.cc LIBS talon::scene)
talon_test(scene scene/task_test.cc LIBS talon::scene)
talon_test(opt opt/problem_test.cc LIBS talon::opt talon::init)
talon_test(opt opt/optimizer_test.cc LIBS talon::opt talon::init)
talon_test(opt opt/residual_test.cc LIBS talon::opt talon::init)
talon_test(opt opt/pad_clearance_test.cc LIBS talon::opt)
talon_test(opt opt/gate_terms_test.cc LIBS talon::opt talon::init)
talon_test(opt opt/throw_terms_test.cc LIBS talon::opt talon::init)
talon_test(init init/heuristic_test.cc LIBS talon::init)

talon_test(sim sim/controller_test.cc LIBS talon::sim)
talon_test(sim sim/simulator_test.cc LIBS talon::sim talon::opt talon::init)
talon_test(sim sim/gate_simulator_test.cc LIBS talon::deploy)
talon_test(sim sim/throw_simulator_test.cc LIBS talon::deploy)
talon_test(sim sim/place_simulator_test.cc LIBS talon::deploy)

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
talon_test(experiments experiments/budget_test.cc LIBS talon::experiments)
talon_test(experiments experiments/init_comparison_test.cc LIBS talon::experiments)
talon_test(experiments experiments/cross_task_test.cc LIBS talon::experiments)
talon_test(apps apps/critic_cli_test.cc LIBS talon::core talon::experiments)
add_dependencies(apps_critic_cli_test talon)
talon_test(apps apps/reproduce_cli_test.cc LIBS talon::core)
add_dependencies(apps_reproduce_cli_test talon)
talon_test(deploy deploy/deployed_planner_test.cc LIBS talon::deploy)
talon_test(deploy deploy/session_test.cc LIBS talon::deploy)
talon_test(deploy deploy/replanner_test.cc LIBS talon::deploy)
talon_test(mission mission/mission_test.cc LIBS talon::mission)
talon_test(mission mission/mission_flight_test.cc LIBS talon::mission)

# The Python module's pytest suite (python/, examples/plan_and_fly.py), one CTest entry.
if(TALON_BUILD_PYTHON)
  add_test(NAME python_pytest
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_pytest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${TALON_PYTHON_DIR};MPLBACKEND=Agg;TALON_BIN=${CMAKE_BINARY_DIR}/bin/talon"
    WORKING_DIRECTORY ${CMAKE_BINARY_DIR}
    TIMEOUT 900)
endif()

# cmake --install into a fresh prefix, a find_package(talon) consumer built against it and
# planning one grasp, the installed program and Python module (tests/install/consumer_test.sh).
if(NOT TALON_SANITIZE)
  add_test(NAME install_consumer
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/consumer_test.sh ${CMAKE_BINARY_DIR}
                   ${PROJECT_SOURCE_DIR} $<$<BOOL:${TALON_BUILD_PYTHON}>:python>)
  # It hides the build tree's viewer bundle for one run: not beside the viewer test.
  set_tests_properties(install_consumer PROPERTIES RESOURCE_LOCK viewer_bundle)
  set_tests_properties(install_consumer PROPERTIES TIMEOUT 900)
endif()

# The viewer: its data and page (GoogleTest) and the page in headless Chromium.
talon_test(view view/viewer_test.cc LIBS talon::view)
if(TALON_VIEWER_BUNDLE)
  add_test(NAME viewer_chromium
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/viewer/viewer_test.sh $<TARGET_FILE:talon>)
  set_tests_properties(viewer_chromium PROPERTIES TIMEOUT 600 RESOURCE_LOCK viewer_bundle)
endif()
