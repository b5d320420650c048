cmake_minimum_required(VERSION 3.25)
project(talon VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(TALON_BUILD_TESTS "Build the tests" ON)
option(TALON_NATIVE "Optimize for this machine's CPU (-march=native); OFF for portable binaries" ON)
option(TALON_BUILD_BENCHMARKS "Build the benchmarks" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# --- Sanitizer and fuzzing builds (cmake/TalonSanitizers.cmake) --------------------------------
# TALON_SANITIZE: everything with ASan + UBSan (scripts/test.sh --sanitize, build-sanitize/).
# TALON_FUZZ: only the parser libraries and the libFuzzer harnesses of fuzz/, with clang
# (scripts/fuzz.sh, build-fuzz/); configured there, so this file stops here in that build.
option(TALON_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(TALON_FUZZ "Build only the libFuzzer harnesses (clang; no LibTorch, MPI, tests)" OFF)
include(cmake/TalonSanitizers.cmake)
if(TALON_FUZZ_CONFIGURED)
  return()
endif()
# --- end of the sanitizer and fuzzing block ----------------------------------------------------

find_package(HDF5 REQUIRED COMPONENTS C)
find_package(MPI REQUIRED COMPONENTS CXX)
find_package(Torch REQUIRED)
find_package(mujoco REQUIRED)
# Debian's target lists a libqhull_r include directory that does not exist (NOTES-deps.md).
set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES /usr/include)

include(cmake/TalonModule.cmake)

add_compile_options(-Wall -Wextra -Wpedantic)
if(TALON_NATIVE)
  add_compile_options(-march=native)
endif()

talon_module(core DEPS Eigen3::Eigen yaml-cpp fmt::fmt)
talon_module(robot DEPS talon::core)
talon_module(traj DEPS talon::core)
talon_module(scene DEPS talon::core)
talon_module(opt DEPS talon::robot talon::traj talon::scene)
talon_module(init DEPS talon::robot talon::scene)
talon_module(sim DEPS talon::robot talon::scene talon::traj nlohmann_json::nlohmann_json)
talon_module(learn DEPS talon::core talon::scene talon::traj nlohmann_json::nlohmann_json)
target_include_directories(talon_learn PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(talon_learn PRIVATE ${HDF5_C_LIBRARIES})
talon_module(planner DEPS talon::opt talon::init talon::learn nlohmann_json::nlohmann_json)
# Training: LibTorch stays in this library (trainer.cc is its one translation unit with torch).
talon_module(train DEPS talon::learn talon::planner talon::critic)
target_link_libraries(talon_train PRIVATE ${TORCH_LIBRARIES})
# The critic at run time (features, ensemble, score; Eigen only) and its training (LibTorch, in
# train/) and the deployed planner that uses it.
talon_module(critic DEPS talon::opt talon::learn)
talon_module(deploy DEPS talon::planner talon::critic)
talon_module(experiments DEPS talon::planner talon::sim talon::learn talon::critic talon::deploy)
target_link_libraries(talon_sim PRIVATE mujoco::mujoco OSMesa)

add_subdirectory(apps/talon)

if(TALON_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(TALON_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
