cmake_minimum_required(VERSION 3.25)
project(talon VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The module libraries are static and also linked into the Python extension: position-
# independent code throughout.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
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
# The test command (scripts/test.sh) turns this on: a warning in project code fails the build.
# Third-party headers are SYSTEM includes (imported targets), so only Talon's code is held to it.
option(TALON_BUILD_PYTHON "Build the Python module talon (pybind11)" ON)
# The viewer's bundle needs npm and the npm registry at build time (once per lock change); OFF
# for an offline build (`talon view` then says the bundle is missing).
option(TALON_BUILD_VIEWER "Bundle the browser viewer (three.js from npm)" ON)
option(TALON_WERROR "Treat warnings in project code as errors" OFF)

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
include(GNUInstallDirs)

add_compile_options(-Wall -Wextra -Wpedantic)
# No floating-point contraction: GCC fuses a * b + c into one FMA wherever inlining lets it, so
# results would depend on how the code is split into functions (a refactor would change plans
# in their last bits, and through L-BFGS in their first). Off, every result is a function of the
# source's arithmetic alone (docs/DECISIONS.md, "Reproducible arithmetic").
add_compile_options(-ffp-contract=off)
if(TALON_WERROR)
  add_compile_options(-Werror)
endif()
if(TALON_NATIVE)
  add_compile_options(-march=native)
endif()

talon_module(core DEPS Eigen3::Eigen yaml-cpp fmt::fmt)
# Eigen's fixed-size types change layout with the vector width (-march=native gives AVX-512
# alignment), so code that shares them with the libraries must be compiled the same way: the
# flag is part of the installed interface (a consumer builds for this CPU; TALON_NATIVE=OFF
# gives portable libraries).
if(TALON_NATIVE)
  target_compile_options(talon_core INTERFACE $<INSTALL_INTERFACE:-march=native>)
endif()
# The data root of an installed tree (core/paths.h), the last place dataRoot() looks.
target_compile_definitions(talon_core PRIVATE
  TALON_INSTALL_DATADIR="${CMAKE_INSTALL_FULL_DATADIR}/talon")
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
# Training: LibTorch stays in this library (trainer.cc is its one translation unit with torch).
talon_module(train DEPS talon::learn talon::planner talon::critic)
target_link_libraries(talon_train PRIVATE ${TORCH_LIBRARIES} MPI::MPI_CXX)
# The critic at run time (features, ensemble, score; Eigen only) and its training (LibTorch, in
# train/) and the deployed planner that uses it.
talon_module(critic DEPS talon::opt talon::learn)
talon_module(deploy DEPS talon::planner talon::critic talon::sim)
# Missions (issue 24): the mission file, its legs' scenes and the mission flown leg by leg.
talon_module(mission DEPS talon::scene talon::deploy talon::view)
talon_module(experiments DEPS talon::planner talon::sim talon::learn talon::critic talon::deploy talon::mission
  talon::view)
target_link_libraries(talon_sim PRIVATE mujoco::mujoco OSMesa)

# The browser viewer: the three.js bundle (web/, npm at build time) and the page writer.
add_subdirectory(web)
talon_module(view DEPS talon::planner talon::sim)
target_compile_definitions(talon_view PRIVATE
  TALON_VIEWER_BUNDLE="${TALON_VIEWER_BUNDLE}" TALON_VIEWER_TEMPLATE="${TALON_VIEWER_TEMPLATE}")
if(TARGET talon_viewer_bundle)
  add_dependencies(talon_view talon_viewer_bundle)
endif()

add_subdirectory(apps/talon)

# Debian's site directory for local installs, whatever CMAKE_INSTALL_LIBDIR is (on Debian with
# the prefix /usr that is lib/x86_64-linux-gnu, outside sys.path).
set(TALON_INSTALL_PYTHONDIR lib/python3/dist-packages)
set(TALON_INSTALL_DATA ${CMAKE_INSTALL_DATADIR}/talon)
if(TALON_BUILD_PYTHON)
  # Debian's interpreter, whose numpy, matplotlib and pytest the module and its tests use (a
  # pyenv or venv python3 first on PATH would otherwise be found).
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  add_subdirectory(python)
endif()

# --- Installation: cmake --install build --prefix PREFIX ----------------------------------------
# Libraries and headers with talonConfig.cmake (find_package(talon)), the talon program, the
# configs, the shipped models, the plot tools and the viewer's page files under share/talon, and
# the Python module under lib/python3/dist-packages.
include(CMakePackageConfigHelpers)
set(TALON_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/talon)
set(talon_exported core robot traj scene opt init sim learn planner critic deploy view experiments
  mission)
foreach(m IN LISTS talon_exported)
  install(TARGETS talon_${m} EXPORT talonTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
endforeach()
install(EXPORT talonTargets NAMESPACE talon:: DESTINATION ${TALON_INSTALL_CMAKEDIR})
configure_package_config_file(cmake/talonConfig.cmake.in
  ${CMAKE_BINARY_DIR}/talonConfig.cmake INSTALL_DESTINATION ${TALON_INSTALL_CMAKEDIR}
  PATH_VARS TALON_INSTALL_DATA CMAKE_INSTALL_BINDIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/talonConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/talonConfig.cmake ${CMAKE_BINARY_DIR}/talonConfigVersion.cmake
        DESTINATION ${TALON_INSTALL_CMAKEDIR})
install(FILES cmake/talon_data_root.cc.in RENAME talon_data_root.cc
        DESTINATION ${TALON_INSTALL_CMAKEDIR})
install(DIRECTORY include/talon DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS talon RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY config tools DESTINATION ${TALON_INSTALL_DATA}
        PATTERN "__pycache__" EXCLUDE)
file(GLOB talon_models CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/models/*.safetensors)
install(FILES ${talon_models} models/MODELS.md DESTINATION ${TALON_INSTALL_DATA}/models)
if(TALON_VIEWER_BUNDLE)
  install(FILES ${TALON_VIEWER_TEMPLATE} ${TALON_VIEWER_BUNDLE} DESTINATION ${TALON_INSTALL_DATA}/web)
endif()

if(TALON_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(TALON_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
