# A program built against an installed cellsched, as a user's project would be (tests/install/
# install_test.sh builds it against a temporary prefix).
cmake_minimum_required(VERSION 3.20)
project(cellsched_consumer LANGUAGES CXX)
find_package(cellsched 0.1 CONFIG REQUIRED)
add_executable(cycle_time main.cpp)
target_link_libraries(cycle_time PRIVATE cellsched::core)  # brings C++20, headers, dependencies
