# A project outside Talon that uses an installed Talon (tests/install/consumer_test.sh).
cmake_minimum_required(VERSION 3.25)
project(talon_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(talon 0.1 REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE talon::planner)
