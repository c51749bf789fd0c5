# Install rules (GNUInstallDirs), the CMake package `cellsched::core` (find_package(cellsched)),
# the pkg-config file, the man page and bash completion generated from the CLI's --help, and the
# CTest test that installs into a temporary prefix and builds tests/install/consumer against it.
# Components: "runtime" (program, shared library, data, docs, man page, completion: what the .deb
# of cmake/package.cmake holds) and "dev" (headers, library namelink, CMake and pkg-config files).
include(CMakePackageConfigHelpers)

# --- The library as installed: ABI version, usage requirements ----------------------------------
# Before 1.0 every minor version may break the ABI and API: the SONAME carries major.minor
# (libcellsched_core.so.0.1) and find_package accepts the same minor version; from 1.0 on, major.
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(CELLSCHED_SOVERSION "0.${PROJECT_VERSION_MINOR}")
  set(CELLSCHED_VERSION_COMPATIBILITY SameMinorVersion)
else()
  set(CELLSCHED_SOVERSION "${PROJECT_VERSION_MAJOR}")
  set(CELLSCHED_VERSION_COMPATIBILITY SameMajorVersion)
endif()
set_target_properties(cellsched_core PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION ${CELLSCHED_SOVERSION} EXPORT_NAME core)
target_compile_features(cellsched_core PUBLIC cxx_std_20)  # the headers use <span>, concepts
get_target_property(CELLSCHED_CORE_TYPE cellsched_core TYPE)
if(CELLSCHED_CORE_TYPE STREQUAL "SHARED_LIBRARY" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # -fPIC makes g++ assume any global function may be interposed and so not inline calls between
  # the library's own functions; nobody interposes them, so keep the static build's code.
  target_compile_options(cellsched_core PRIVATE -fno-semantic-interposition)
endif()
# The installed program finds the installed library wherever the prefix is (~/.local, /opt, /usr).
file(RELATIVE_PATH CELLSCHED_BIN_TO_LIB "/prefix/${CMAKE_INSTALL_BINDIR}" "/prefix/${CMAKE_INSTALL_LIBDIR}")
set_target_properties(cellsched PROPERTIES INSTALL_RPATH "$ORIGIN/${CELLSCHED_BIN_TO_LIB}")

# --- Program, library, headers -------------------------------------------------------------------
set(CELLSCHED_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/cellsched)
install(TARGETS cellsched RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
install(TARGETS cellsched_core EXPORT cellschedTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT runtime NAMELINK_COMPONENT dev
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/cellsched DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  COMPONENT dev FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h")

# --- CMake package and pkg-config ----------------------------------------------------------------
install(EXPORT cellschedTargets NAMESPACE cellsched:: FILE cellschedTargets.cmake
  DESTINATION ${CELLSCHED_INSTALL_CMAKEDIR} COMPONENT dev)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/cellschedConfig.cmake.in
  ${PROJECT_BINARY_DIR}/cellschedConfig.cmake INSTALL_DESTINATION ${CELLSCHED_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cellschedConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY ${CELLSCHED_VERSION_COMPATIBILITY})
install(FILES ${PROJECT_BINARY_DIR}/cellschedConfig.cmake ${PROJECT_BINARY_DIR}/cellschedConfigVersion.cmake
  DESTINATION ${CELLSCHED_INSTALL_CMAKEDIR} COMPONENT dev)
# cellsched.pc finds its prefix from its own place (${pcfiledir}), so `--prefix` at install time
# and a moved prefix both work.
file(RELATIVE_PATH CELLSCHED_PC_TO_PREFIX "/prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/prefix")
string(REGEX REPLACE "/$" "" CELLSCHED_PC_TO_PREFIX "${CELLSCHED_PC_TO_PREFIX}")
if(CELLSCHED_CORE_TYPE STREQUAL "STATIC_LIBRARY")
  set(CELLSCHED_PC_LIBS_PRIVATE "-pthread")
endif()
configure_file(${PROJECT_SOURCE_DIR}/cmake/cellsched.pc.in ${PROJECT_BINARY_DIR}/cellsched.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/cellsched.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig
  COMPONENT dev)

# --- Data and docs -------------------------------------------------------------------------------
# share/cellsched/schema/cell.schema.json, share/cellsched/configs/*.json, share/doc/cellsched/.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/configs/schema DESTINATION ${CMAKE_INSTALL_DATADIR}/cellsched
  COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/cellsched/configs
  COMPONENT runtime FILES_MATCHING PATTERN "*.json" PATTERN "schema" EXCLUDE)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs COMPONENT runtime)

# --- Man page and bash completion from the --help texts ------------------------------------------
# cmake/cli_docs.sh runs the built program: `cellsched --help` lists the subcommands, each
# `cellsched SUB --help` gives a man page section and the completion's options. Left out of
# sanitizer and fuzz builds, whose program is not the one installed.
find_program(CELLSCHED_HELP2MAN help2man)
if(NOT CELLSCHED_SANITIZE)
  set(CELLSCHED_CLI_DOCS_DEPENDS cellsched ${PROJECT_SOURCE_DIR}/cmake/cli_docs.sh)
  add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/completion/cellsched
    COMMAND bash ${PROJECT_SOURCE_DIR}/cmake/cli_docs.sh completion $<TARGET_FILE:cellsched>
            ${PROJECT_BINARY_DIR}/completion/cellsched
    DEPENDS ${CELLSCHED_CLI_DOCS_DEPENDS} VERBATIM)
  set(CELLSCHED_CLI_DOCS ${PROJECT_BINARY_DIR}/completion/cellsched)
  install(FILES ${PROJECT_BINARY_DIR}/completion/cellsched
    DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions COMPONENT runtime)
  if(CELLSCHED_HELP2MAN)
    add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/man/cellsched.1
      COMMAND bash ${PROJECT_SOURCE_DIR}/cmake/cli_docs.sh man $<TARGET_FILE:cellsched>
              ${PROJECT_BINARY_DIR}/man/cellsched.1 ${CELLSCHED_HELP2MAN}
      DEPENDS ${CELLSCHED_CLI_DOCS_DEPENDS} VERBATIM)
    list(APPEND CELLSCHED_CLI_DOCS ${PROJECT_BINARY_DIR}/man/cellsched.1)
    install(FILES ${PROJECT_BINARY_DIR}/man/cellsched.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1
      COMPONENT runtime)
  else()
    message(WARNING "help2man not found (Debian's help2man; scripts/setup.sh installs it): "
                    "no man page is built or installed")
  endif()
  add_custom_target(cellsched_cli_docs ALL DEPENDS ${CELLSCHED_CLI_DOCS})
endif()

# --- Test: install, build a consumer with find_package and pkg-config, compare with the CLI ------
# Only with the shared library: not in sanitizer and fuzz builds (static and instrumented; the
# plain suite covers installing) nor with -DCELLSCHED_SHARED=OFF. RESOURCE_LOCK: `cmake --install`
# and cpack both read the build folder and write its install_manifest.txt.
set(CELLSCHED_INSTALL_TESTS OFF)
if(CELLSCHED_BUILD_TESTS AND NOT CELLSCHED_SANITIZE AND CELLSCHED_CORE_TYPE STREQUAL "SHARED_LIBRARY")
  set(CELLSCHED_INSTALL_TESTS ON)
endif()
if(CELLSCHED_INSTALL_TESTS)
  add_test(NAME Install.FindPackageConsumer
    COMMAND bash ${PROJECT_SOURCE_DIR}/tests/install/install_test.sh
            ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${PROJECT_VERSION})
  set_tests_properties(Install.FindPackageConsumer PROPERTIES
    LABELS install TIMEOUT 600 RESOURCE_LOCK cellsched_build_tree
    ENVIRONMENT "CELLSCHED_CXX=${CMAKE_CXX_COMPILER};CELLSCHED_CXX_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER};CELLSCHED_GENERATOR=${CMAKE_GENERATOR}")
endif()
