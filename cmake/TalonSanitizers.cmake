# Sanitizer and fuzzing builds, included from the top-level CMakeLists.txt before the heavy
# find_package calls.
#
#  TALON_SANITIZE=ON  every target (libraries, talon, tests, benchmarks) built with
#                     AddressSanitizer + UndefinedBehaviorSanitizer; any UB report aborts.
#                     Driven by `scripts/test.sh --sanitize` (build folder build-sanitize/).
#  TALON_FUZZ=ON      only the libraries the libFuzzer harnesses in fuzz/ need, instrumented
#                     with -fsanitize=fuzzer-no-link,address,undefined, and the harnesses
#                     (clang only). No LibTorch, MPI, talon program, tests or benchmarks: the
#                     top-level file returns right after this one (TALON_FUZZ_CONFIGURED).
#                     Driven by `scripts/fuzz.sh` (build folder build-fuzz/).

if(TALON_SANITIZE AND TALON_FUZZ)
  message(FATAL_ERROR "TALON_SANITIZE and TALON_FUZZ are separate builds; enable one of them")
endif()

set(TALON_FUZZ_CONFIGURED OFF)

if(TALON_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(TALON_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TALON_FUZZ needs clang with libFuzzer (scripts/fuzz.sh uses clang++-16); "
                        "this is ${CMAKE_CXX_COMPILER_ID}")
  endif()
  # Everything is instrumented for coverage and the sanitizers; only the harness executables
  # link libFuzzer's main (fuzz/CMakeLists.txt). The macro is the usual signal to code that
  # wants to relax checks a fuzzer cannot pass (e.g. checksums); Talon does not use it yet.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined -g)
  add_compile_definitions(FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION)
  add_link_options(-fsanitize=address,undefined)

  find_package(HDF5 REQUIRED COMPONENTS C)
  find_package(mujoco REQUIRED)
  # Debian's target lists a libqhull_r include directory that does not exist (NOTES-deps.md).
  set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES /usr/include)

  include(${PROJECT_SOURCE_DIR}/cmake/TalonModule.cmake)
  add_compile_options(-Wall -Wextra -Wpedantic)
  if(TALON_NATIVE)
    add_compile_options(-march=native)
  endif()

  # The modules the harnesses link, with the same dependencies as in the top-level file
  # (keep in step with it; `train` is not here: its evolution.cc is compiled into the
  # evolution harness, see fuzz/CMakeLists.txt).
  talon_module(core DEPS Eigen3::Eigen yaml-cpp fmt::fmt)
  talon_module(robot DEPS talon::core)
  talon_module(traj DEPS talon::core)
  talon_module(scene DEPS talon::core)
  talon_module(opt DEPS talon::robot talon::traj talon::scene)
  talon_module(init DEPS talon::robot talon::scene)
  talon_module(sim DEPS talon::robot talon::scene talon::traj nlohmann_json::nlohmann_json)
  talon_module(learn DEPS talon::core talon::scene talon::traj nlohmann_json::nlohmann_json)
  target_include_directories(talon_learn SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
  target_link_libraries(talon_learn PRIVATE ${HDF5_C_LIBRARIES})
  talon_module(planner DEPS talon::opt talon::init talon::learn nlohmann_json::nlohmann_json)
  talon_module(critic DEPS talon::opt talon::learn)
  talon_module(deploy DEPS talon::planner talon::critic talon::sim)
  talon_module(view DEPS talon::planner talon::sim)
  # The viewer's page files are not needed by the harnesses (rolloutMismatch only).
  target_compile_definitions(talon_view PRIVATE TALON_VIEWER_BUNDLE="" TALON_VIEWER_TEMPLATE="")
  talon_module(experiments DEPS talon::planner talon::sim talon::learn talon::critic
    talon::deploy talon::view)
  target_link_libraries(talon_sim PRIVATE mujoco::mujoco OSMesa)

  add_subdirectory(${PROJECT_SOURCE_DIR}/fuzz ${CMAKE_BINARY_DIR}/fuzz-targets)
  set(TALON_FUZZ_CONFIGURED ON)
endif()
