# The Debian package: `cpack -G DEB` in the build folder writes cellsched_<version>_<arch>.deb
# with the "runtime" component of cmake/install.cmake (program, shared library, data, docs, man
# page, completion) under /usr. Depends is computed by dpkg-shlibdeps (Debian's dpkg-dev) from the
# binaries, so it names the runtime library packages (libtbb12, libspdlog1.x, ...), not the -dev
# ones; the headers and CMake/pkg-config files (component "dev") are for installs from source.
set(CPACK_PACKAGE_NAME cellsched)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "cellsched")
set(CPACK_PACKAGE_CONTACT "cellsched developers <cellsched@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "time-optimal task scheduling for two robot arms")
string(CONCAT CPACK_PACKAGE_DESCRIPTION
  "cellsched plans the tours of two robot arms over a cell's task points, choosing each point's "
  "arm configuration, so that the cycle time is short and the arms never collide: a genetic "
  "algorithm (paper or memetic preset, island model), an exact solver for small cells and the "
  "two-phase baseline, with a checker for given schedules.")
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_INSTALL_CMAKE_PROJECTS "${PROJECT_BINARY_DIR};cellsched;runtime;/")
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_GENERATE_SHLIBS ON)  # shlibs file and ldconfig trigger for the library
set(CPACK_SOURCE_GENERATOR TGZ)
set(CPACK_SOURCE_IGNORE_FILES "/\\\\.git/" "/build[^/]*/")
include(CPack)

# --- Test: cpack, unpack, run the unpacked program on the runtime packages only ----------------
if(CELLSCHED_INSTALL_TESTS)  # cmake/install.cmake: plain builds with the shared library
  add_test(NAME Package.DebRuntimeOnly
    COMMAND bash ${PROJECT_SOURCE_DIR}/tests/install/package_test.sh
            ${PROJECT_BINARY_DIR} ${PROJECT_VERSION})
  set_tests_properties(Package.DebRuntimeOnly PROPERTIES
    LABELS package TIMEOUT 600 RESOURCE_LOCK cellsched_build_tree)
endif()
