# libFuzzer harnesses, one per parser (configured only with TALON_FUZZ=ON, from
# cmake/TalonSanitizers.cmake). Built into <build>/fuzz/fuzz_<name>; run by scripts/fuzz.sh.

add_library(talon_fuzz_support STATIC support/fuzz_input.cc)
target_include_directories(talon_fuzz_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(talon_fuzz_support PUBLIC talon::core)
# The one real plan of the seeds and of the harnesses that need its trajectory.
add_library(talon_fuzz_seed_plan STATIC support/seed_plan.cc)
target_link_libraries(talon_fuzz_seed_plan PUBLIC talon_fuzz_support talon::planner)

set(TALON_FUZZERS)

# talon_fuzzer(NAME LIBS ... [SOURCES ...]): the harness NAME_fuzz.cc -> fuzz_NAME.
function(talon_fuzzer name)
  cmake_parse_arguments(ARG "" "" "LIBS;SOURCES" ${ARGN})
  add_executable(fuzz_${name} ${name}_fuzz.cc ${ARG_SOURCES})
  target_link_libraries(fuzz_${name} PRIVATE talon_fuzz_support ${ARG_LIBS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  set(TALON_FUZZERS ${TALON_FUZZERS} fuzz_${name} PARENT_SCOPE)
endfunction()

talon_fuzzer(scene_yaml LIBS talon::scene)
talon_fuzzer(robot_yaml LIBS talon::robot)
talon_fuzzer(optimizer_yaml LIBS talon::opt)
talon_fuzzer(sim_yaml LIBS talon::sim)
talon_fuzzer(heuristic_yaml LIBS talon::init)
# loadEvolutionSettings is in the LibTorch-linked train library; its file is compiled here
# with a stub for the one LibTorch function it calls during a run (see the harness).
talon_fuzzer(evolution_yaml LIBS talon::planner
             SOURCES ${PROJECT_SOURCE_DIR}/src/train/evolution.cc support/trainer_stub.cc)
talon_fuzzer(trajectory_json LIBS talon::planner)
talon_fuzzer(safetensors LIBS talon::learn)
talon_fuzzer(prior LIBS talon::planner)
talon_fuzzer(dataset_h5 LIBS talon::learn)
target_include_directories(fuzz_dataset_h5 PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(fuzz_dataset_h5 PRIVATE ${HDF5_C_LIBRARIES})
# The CLI's own helpers (parseCondition, splitList) are compiled in from apps/talon.
talon_fuzzer(cli_numbers LIBS talon::planner CLI11::CLI11 nlohmann_json::nlohmann_json
             SOURCES ${PROJECT_SOURCE_DIR}/apps/talon/cli_util.cc)
target_include_directories(fuzz_cli_numbers PRIVATE ${PROJECT_SOURCE_DIR}/apps/talon)
talon_fuzzer(rollout_list LIBS talon::experiments)
talon_fuzzer(critic LIBS talon::critic)
talon_fuzzer(outcome_json LIBS talon::sim)
talon_fuzzer(rollout_csv LIBS talon::view talon_fuzz_seed_plan)

add_custom_target(fuzzers DEPENDS ${TALON_FUZZERS})

# Seed inputs written with Talon's own writers (scripts/fuzz.sh runs it before fuzzing).
add_executable(fuzz_make_seeds tools/make_seeds.cc)
target_link_libraries(fuzz_make_seeds PRIVATE talon_fuzz_seed_plan talon::critic talon::sim)
set_target_properties(fuzz_make_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
add_dependencies(fuzzers fuzz_make_seeds)
