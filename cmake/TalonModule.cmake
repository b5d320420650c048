# talon_module(NAME DEPS ...): one module = one folder = one library target talon::NAME.
# Sources are src/NAME/*.cc, public headers include/talon/NAME/*.h.
function(talon_module name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.cc)
  add_library(talon_${name} ${sources})
  add_library(talon::${name} ALIAS talon_${name})
  target_include_directories(talon_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
  set_target_properties(talon_${name} PROPERTIES EXPORT_NAME ${name})
  target_link_libraries(talon_${name} PUBLIC ${ARG_DEPS})
  target_compile_definitions(talon_${name} PUBLIC
    TALON_VERSION="${PROJECT_VERSION}"
    $<BUILD_INTERFACE:TALON_SOURCE_DIR="${PROJECT_SOURCE_DIR}">)
  # (Only the build tree knows the source tree: installed users find the data through
  # talon::dataRoot(), core/paths.h.)
endfunction()

# talon_test(MODULE FILE LIBS ... [LABELS ...]): one GoogleTest executable per test file; its
# tests carry the CTest labels given (`cli`: the command-line tests that run the talon program,
# the part of the suite CI also runs against the sanitizer build, scripts/sanitize.sh --fast).
function(talon_test module file)
  cmake_parse_arguments(ARG "" "" "LIBS;LABELS" ${ARGN})
  get_filename_component(stem ${file} NAME_WE)
  set(target ${module}_${stem})
  add_executable(${target} ${file})
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} talon_test_support GTest::gtest_main)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  # No test skips itself; gtest reports a fixture whose SetUpTestSuite failed as "[  SKIPPED ]",
  # which CMake's default SKIP_REGULAR_EXPRESSION would count as skipped instead of failed.
  set(labels "")
  if(ARG_LABELS)
    set(labels LABELS "${ARG_LABELS}")
  endif()
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT 600 SKIP_REGULAR_EXPRESSION "TALON-TESTS-NEVER-SKIP" ${labels})
endfunction()
