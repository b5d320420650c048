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
option(TALON_BUILD_BENCHMARKS "Build the benchmarks" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Torch REQUIRED)
find_package(mujoco REQUIRED)
# Debian's target lists a libqhull_r include directory that does not exist (NOTES-deps.md).
set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES /usr/include)

include(cmake/TalonModule.cmake)

add_compile_options(-Wall -Wextra -Wpedantic)

talon_module(core DEPS Eigen3::Eigen yaml-cpp fmt::fmt)
talon_module(robot DEPS talon::core)
talon_module(traj DEPS talon::core)
talon_module(scene DEPS talon::core)
talon_module(opt DEPS talon::robot talon::traj talon::scene)
talon_module(init DEPS talon::robot talon::scene)
talon_module(sim DEPS talon::robot talon::scene talon::traj)
talon_module(learn DEPS talon::core talon::scene nlohmann_json::nlohmann_json)
target_include_directories(talon_learn PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(talon_learn PRIVATE ${HDF5_C_LIBRARIES})
# LibTorch stays in this one library (one translation unit), used only by training commands.
add_library(talon_learn_torch src/learn_torch/trainer.cc src/learn_torch/evolution.cc)
add_library(talon::learn_torch ALIAS talon_learn_torch)
target_link_libraries(talon_learn_torch PUBLIC talon::learn talon::opt talon::init PRIVATE ${TORCH_LIBRARIES})
talon_module(experiments DEPS talon::opt talon::init talon::sim talon::learn)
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
