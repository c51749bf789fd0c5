cmake_minimum_required(VERSION 3.20)
project(cellsched VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(CELLSCHED_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CELLSCHED_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(CELLSCHED_NATIVE "Optimise for the build machine's CPU (-march=native)" OFF)
# Sanitizer builds (scripts/test.sh --sanitize): "address,undefined" or "thread"; empty for none.
set(CELLSCHED_SANITIZE "" CACHE STRING "Sanitizers to build with: address,undefined | thread | empty")
# libFuzzer targets in fuzz/ (clang only; scripts/fuzz.sh). Instruments the whole build for coverage
# and builds it with AddressSanitizer and UndefinedBehaviorSanitizer.
option(CELLSCHED_FUZZ "Build the libFuzzer targets in fuzz/ (clang)" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 QUIET)
find_package(Threads REQUIRED)
include(GNUInstallDirs)

add_compile_options(-Wall -Wextra -Wpedantic)
if(CELLSCHED_NATIVE)
  add_compile_options(-march=native)
endif()
if(CELLSCHED_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CELLSCHED_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  if(CELLSCHED_SANITIZE)
    message(FATAL_ERROR "CELLSCHED_FUZZ brings its own sanitizers; leave CELLSCHED_SANITIZE empty")
  endif()
  set(CELLSCHED_SANITIZE "address,undefined")
  # Coverage instrumentation everywhere; only the fuzz targets link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(CELLSCHED_SANITIZE)
  if(NOT CELLSCHED_SANITIZE MATCHES "^(address,undefined|undefined,address|address|undefined|thread)$")
    message(FATAL_ERROR "CELLSCHED_SANITIZE must be address,undefined, address, undefined or thread, "
                        "got \"${CELLSCHED_SANITIZE}\"")
  endif()
  add_compile_options(-fsanitize=${CELLSCHED_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${CELLSCHED_SANITIZE})
  if(CELLSCHED_SANITIZE MATCHES "undefined")
    # Undefined behaviour fails the test instead of printing a line nobody reads.
    add_compile_options(-fno-sanitize-recover=undefined)
  endif()
endif()

file(GLOB_RECURSE CELLSCHED_CORE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cpp)
list(FILTER CELLSCHED_CORE_SOURCES EXCLUDE REGEX "/src/cli/")
# Shared (installed with a SONAME: cmake/install.cmake) unless a sanitizer or fuzz build, which keep
# the static library they were written for: instrumented code in one binary, no runtime in a .so.
if(CELLSCHED_SANITIZE)
  set(CELLSCHED_SHARED_DEFAULT OFF)
else()
  set(CELLSCHED_SHARED_DEFAULT ON)
endif()
option(CELLSCHED_SHARED "Build cellsched_core as a shared library" ${CELLSCHED_SHARED_DEFAULT})
if(CELLSCHED_SHARED)
  add_library(cellsched_core SHARED ${CELLSCHED_CORE_SOURCES})
else()
  add_library(cellsched_core STATIC ${CELLSCHED_CORE_SOURCES})
endif()
add_library(cellsched::core ALIAS cellsched_core)
target_include_directories(cellsched_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                                 $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(cellsched_core PUBLIC Eigen3::Eigen TBB::tbb nlohmann_json::nlohmann_json
                                            spdlog::spdlog Threads::Threads)
target_compile_definitions(cellsched_core PUBLIC CELLSCHED_VERSION="${PROJECT_VERSION}")

file(GLOB CELLSCHED_CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/cli/*.cpp)
# The command line, compiled once and linked into `cellsched` (every island in this process:
# src/cli/ranks/local.cpp) and, with CELLSCHED_MPI, into `cellsched-mpi` (islands spread over the
# ranks of an Open MPI job: src/cli/ranks/mpi.cpp).
add_library(cellsched_cli OBJECT ${CELLSCHED_CLI_SOURCES})
target_include_directories(cellsched_cli PUBLIC ${PROJECT_SOURCE_DIR}/src/cli)
target_link_libraries(cellsched_cli PUBLIC cellsched_core)
if(TARGET CLI11::CLI11)
  target_link_libraries(cellsched_cli PUBLIC CLI11::CLI11)
endif()
# `cellsched serve` (src/cli/serve_*.cpp): HTTP with Debian's cpp-httplib (its compiled library,
# with the defines its pkg-config file names) and the job records in SQLite.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB IMPORTED_TARGET cpp-httplib)
find_package(SQLite3)
if(NOT HTTPLIB_FOUND OR NOT SQLite3_FOUND)
  message(FATAL_ERROR "cellsched serve needs libcpp-httplib-dev and libsqlite3-dev "
                      "(scripts/setup.sh installs them)")
endif()
target_link_libraries(cellsched_cli PUBLIC PkgConfig::HTTPLIB SQLite::SQLite3)
add_executable(cellsched ${PROJECT_SOURCE_DIR}/src/cli/ranks/local.cpp)
target_link_libraries(cellsched PRIVATE cellsched_cli)
option(CELLSCHED_MPI "Also build cellsched-mpi, whose islands spread over Open MPI ranks" OFF)
if(CELLSCHED_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  add_executable(cellsched-mpi ${PROJECT_SOURCE_DIR}/src/cli/ranks/mpi.cpp)
  target_link_libraries(cellsched-mpi PRIVATE cellsched_cli MPI::MPI_CXX)
  set_target_properties(cellsched-mpi PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endif()
set_target_properties(cellsched PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
# `cellsched report`: the page's files and three.js embedded at build time.
include(${PROJECT_SOURCE_DIR}/cmake/report.cmake)

if(CELLSCHED_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # One executable per tests/test_*.cpp, so a module's tests build and run on their own.
  file(GLOB CELLSCHED_TEST_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/test_*.cpp)
  foreach(test_source ${CELLSCHED_TEST_SOURCES})
    get_filename_component(test_name ${test_source} NAME_WE)
    add_executable(${test_name} ${test_source})
    target_link_libraries(${test_name} PRIVATE cellsched_core GTest::gtest GTest::gtest_main)
    target_compile_definitions(${test_name} PRIVATE
      CELLSCHED_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      CELLSCHED_CLI="$<TARGET_FILE:cellsched>")
    file(READ ${test_source} test_text)
    string(REGEX MATCH "CELLSCHED_CLI|run_cli\\(" uses_cli "${test_text}")
    if(uses_cli)  # end-to-end tests run the CLI binary (tests/test_support.hpp: run_cli)
      add_dependencies(${test_name} cellsched)
    endif()
    gtest_discover_tests(${test_name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  endforeach()
  # The dashboard of `cellsched serve` in headless chromium (tests/browser, as report_browser).
  add_test(NAME Serve.Dashboard
           COMMAND ${CELLSCHED_NODE} ${PROJECT_SOURCE_DIR}/tests/browser/dashboard_test.mjs
                   --cli $<TARGET_FILE:cellsched> --source ${PROJECT_SOURCE_DIR}
                   --screenshot ${CMAKE_BINARY_DIR}/dashboard.png)
  set_tests_properties(Serve.Dashboard PROPERTIES TIMEOUT 120)
  # The structural rules of docs/architecture.md (layers, include cycles, file and function sizes).
  find_package(Python3 COMPONENTS Interpreter QUIET)
  if(Python3_Interpreter_FOUND)
    add_test(NAME Structure.LayersCyclesAndSizes
             COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tests/structure/check_structure.py
                     ${PROJECT_SOURCE_DIR})
    # Every example config against the JSON Schema (skipped where python3-jsonschema is missing).
    add_test(NAME Schema.ExampleConfigsValidate
             COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tests/schema/validate_configs.py
                     ${PROJECT_SOURCE_DIR})
    set_tests_properties(Schema.ExampleConfigsValidate PROPERTIES SKIP_RETURN_CODE 77)
    # cellsched-mpi against in-process solve over real mpirun jobs of 1–3 ranks (tests/mpi).
    if(CELLSCHED_MPI)
      foreach(mpi_case Paper Memetic Checkpoint Stop Signal Died)
        add_test(NAME Mpi.${mpi_case}
                 COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tests/mpi/test_mpi.py
                         $<TARGET_FILE:cellsched> $<TARGET_FILE:cellsched-mpi>
                         ${MPIEXEC_EXECUTABLE} ${PROJECT_SOURCE_DIR} ${mpi_case})
        set_tests_properties(Mpi.${mpi_case} PROPERTIES TIMEOUT 300 RESOURCE_LOCK mpi)
      endforeach()
    endif()
    # `cellsched serve` over real HTTP on 127.0.0.1 (tests/serve/test_serve.py, stdlib only).
    foreach(serve_case Lifecycle Restart BadRequests Token Certification)
      add_test(NAME Serve.${serve_case}
               COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tests/serve/test_serve.py
                       $<TARGET_FILE:cellsched> ${PROJECT_SOURCE_DIR} ${serve_case})
      set_tests_properties(Serve.${serve_case} PROPERTIES TIMEOUT 120)
    endforeach()
  else()
    message(STATUS "python3 not found: the structure and schema tests are skipped")
  endif()
endif()

if(CELLSCHED_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    file(GLOB CELLSCHED_BENCH_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/bench/bench_*.cpp)
    foreach(bench_source ${CELLSCHED_BENCH_SOURCES})
      get_filename_component(bench_name ${bench_source} NAME_WE)
      add_executable(${bench_name} ${bench_source})
      target_link_libraries(${bench_name} PRIVATE cellsched_core benchmark::benchmark)
      # For benchmarks that read the source tree's files (configs/meshes/fixture.stl).
      target_compile_definitions(${bench_name} PRIVATE CELLSCHED_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
      set_target_properties(${bench_name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
    endforeach()
  endif()
  # The pagmo2 peer (bench/peer_pagmo.cpp, docs/studies.md "Peer: pagmo2"): a plain program, not a
  # Google Benchmark one, built only where Debian's libpagmo-dev is installed (scripts/setup.sh).
  find_package(pagmo QUIET)
  if(TARGET Pagmo::pagmo)
    add_executable(peer_pagmo ${PROJECT_SOURCE_DIR}/bench/peer_pagmo.cpp)
    target_link_libraries(peer_pagmo PRIVATE cellsched_core Pagmo::pagmo)
    if(TARGET CLI11::CLI11)
      target_link_libraries(peer_pagmo PRIVATE CLI11::CLI11)
    endif()
    set_target_properties(peer_pagmo PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
  else()
    message(STATUS "pagmo2 (Debian's libpagmo-dev) not found: bench/peer_pagmo is skipped")
  endif()
  # One exchange between cellsched-mpi's ranks without waiting (bench/RESULTS.md, issue 20).
  if(CELLSCHED_MPI)
    add_executable(mpi_exchange ${PROJECT_SOURCE_DIR}/bench/mpi_exchange.cpp)
    target_link_libraries(mpi_exchange PRIVATE MPI::MPI_CXX)
    set_target_properties(mpi_exchange PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
  endif()
endif()

if(CELLSCHED_FUZZ)
  # One libFuzzer program per fuzz/fuzz_*.cpp; CELLSCHED_SOURCE_DIR lets them find configs/.
  file(GLOB CELLSCHED_FUZZ_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/fuzz/fuzz_*.cpp)
  foreach(fuzz_source ${CELLSCHED_FUZZ_SOURCES})
    get_filename_component(fuzz_name ${fuzz_source} NAME_WE)
    add_executable(${fuzz_name} ${fuzz_source})
    target_link_libraries(${fuzz_name} PRIVATE cellsched_core)
    target_compile_definitions(${fuzz_name} PRIVATE CELLSCHED_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_compile_options(${fuzz_name} PRIVATE -fsanitize=fuzzer)
    target_link_options(${fuzz_name} PRIVATE -fsanitize=fuzzer)
    set_target_properties(${fuzz_name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  endforeach()
endif()

# Installing (GNUInstallDirs layout, the CMake package cellsched::core, pkg-config, man page,
# completion) and the .deb (CPack); each registers its own CTest test (docs/architecture.md, Layout).
include(${PROJECT_SOURCE_DIR}/cmake/install.cmake)
include(${PROJECT_SOURCE_DIR}/cmake/package.cmake)
