find_package(GTest REQUIRED)
include(GoogleTest)

# The GoogleTest files tests/test_<component>.cpp, one per component, make one executable,
# wpg_tests. With WPG_UNITY_BUILD_TESTS (the default) they compile as one translation unit, so
# Eigen, GoogleTest and wpg are parsed, and the templates the files have in common instantiated,
# once rather than once per file (docs/performance.md, "Building the tests"). Names at namespace
# scope, even in an unnamed namespace, must therefore differ from one test file to another.
# The program counts its allocations (support/allocation_counter.cpp replaces operator new) and
# has Eigen's runtime malloc check compiled in, for the tests that show a loop allocates nothing.
file(GLOB WPG_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(wpg_tests ${WPG_TEST_SOURCES} support/allocation_counter.cpp)
set_source_files_properties(support/allocation_counter.cpp
                            PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
set_target_properties(wpg_tests PROPERTIES UNITY_BUILD ${WPG_UNITY_BUILD_TESTS}
                                           UNITY_BUILD_BATCH_SIZE 0)
target_compile_definitions(wpg_tests PRIVATE EIGEN_RUNTIME_NO_MALLOC)
# WPG_TESTS_CXX_FLAGS: flags for this program after the build type's. The dev preset compiles
# at -Og and sets -O1 here: -Og does not inline Eigen's fixed-size kernels, and the suite's
# statistical tests, which run them for millions of samples, took 27 CPU-s more than at -O1, more
# than the 9 s -Og saves in compiling this program (docs/performance.md, "Building the tests").
set(WPG_TESTS_CXX_FLAGS "" CACHE STRING "Compiler flags for wpg_tests after the build type's")
separate_arguments(tests_cxx_flags UNIX_COMMAND "${WPG_TESTS_CXX_FLAGS}")
target_compile_options(wpg_tests PRIVATE ${tests_cxx_flags})
target_link_libraries(wpg_tests PRIVATE wpg::wpg wpg_warnings GTest::gtest_main Threads::Threads)
gtest_discover_tests(wpg_tests DISCOVERY_MODE PRE_TEST
                     PROPERTIES ENVIRONMENT "WPG_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
# The firmware's tests (test_rig_conformance.cpp, "The firmware in QEMU") run its image from
# ../firmware beside this program, with the qemu-system-arm on PATH; they skip without them.
if(TARGET wpg_firmware)
  add_dependencies(wpg_tests wpg_firmware)
endif()

# The trial log and checkpoint once more on the standard-C++ path of detail/file_io.hpp, the one a
# non-POSIX system compiles.
add_executable(test_files_portable test_files.cpp)
target_compile_definitions(test_files_portable PRIVATE WPG_PORTABLE_FILES)
target_link_libraries(test_files_portable PRIVATE wpg::wpg wpg_warnings GTest::gtest_main)
gtest_discover_tests(test_files_portable DISCOVERY_MODE PRE_TEST TEST_PREFIX portable.)

# The package seen from outside: install into a temporary prefix, then configure, build and run a
# separate consumer project through find_package, add_subdirectory and FetchContent. The
# find_package test also runs the installed tools (examples/ and benchmarks/ name them), so it
# needs them built.
get_property(installed_tools GLOBAL PROPERTY WPG_INSTALLED_TOOLS)
string(REPLACE ";" "," installed_tools "${installed_tools}")
foreach(mode IN ITEMS find_package add_subdirectory fetch_content)
  add_test(NAME package.${mode}
           COMMAND ${CMAKE_COMMAND} -DWPG_SOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -DWPG_BINARY_DIR=${PROJECT_BINARY_DIR}
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package/${mode} -DMODE=${mode}
                   -DGENERATOR=${CMAKE_GENERATOR} -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                   -DTOOLS=${installed_tools} -DBINDIR=${CMAKE_INSTALL_BINDIR}
                   "-DVERSION_LINE=${PROJECT_VERSION} (${WPG_GIT_COMMIT})"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/package/run_consumer.cmake)
  set_tests_properties(package.${mode} PROPERTIES LABELS package TIMEOUT 600)
endforeach()

# wpg-learn end to end: bad flags, no clobbering, and resume after SIGKILL.
if(WPG_BUILD_EXAMPLES)
  add_test(NAME cli.wpg_learn COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/wpg_learn.sh
                                      $<TARGET_FILE:wpg-learn>)
  set_tests_properties(cli.wpg_learn PROPERTIES TIMEOUT 300)
  # wpg-learn against wpg-rig-sim over TCP: same log as the mock, faults, stalls, absent rig.
  add_test(NAME cli.wpg_learn_rig COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/wpg_learn_rig.sh
                                          $<TARGET_FILE:wpg-learn> $<TARGET_FILE:wpg-rig-sim>)
  set_tests_properties(cli.wpg_learn_rig PROPERTIES TIMEOUT 300)
endif()

# The firmware: its images link no allocator (the build checks it too), and wpg-learn runs 20
# trials against it in QEMU.
if(TARGET wpg_firmware)
  find_program(WPG_ARM_NM arm-none-eabi-nm REQUIRED)
  foreach(variant IN ITEMS sim board)
    add_test(NAME firmware.no_heap.${variant}
             COMMAND ${CMAKE_COMMAND} -DNM=${WPG_ARM_NM}
                     -DELF=${WPG_FIRMWARE_DIR}/wpg-fw-${variant}.elf
                     -P ${PROJECT_SOURCE_DIR}/firmware/cmake/check_no_heap.cmake)
  endforeach()
  if(WPG_BUILD_EXAMPLES)
    add_test(NAME cli.wpg_learn_firmware
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/wpg_learn_firmware.sh
                     $<TARGET_FILE:wpg-learn> ${WPG_QEMU_ARM} ${WPG_FIRMWARE_DIR}/wpg-fw-sim.elf)
    set_tests_properties(cli.wpg_learn_firmware PROPERTIES TIMEOUT 120)
  endif()
endif()

# wpg-snr-curves' closed-form column against exact Gauss quadrature in numpy/scipy, 1e-12.
if(TARGET wpg-snr-curves)
  add_test(NAME cli.snr_closed_form COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/snr_closed_form.sh
                                            $<TARGET_FILE:wpg-snr-curves>)
  set_tests_properties(cli.snr_closed_form PROPERTIES TIMEOUT 120)
endif()

# Every executable: --version, --help with examples and exit codes, exit code 2 for a bad flag or
# value, 1 for a runtime error.
set(tools)
foreach(tool IN ITEMS wpg-learn wpg-rig-sim wpg-snr-curves wpg-quadratic wpg-carriage
                      mock_plate_optimum mock_plate_figures mock_plate_serve learning_curves reward_signals
                      stroke_waveforms stroke_optimum)
  if(TARGET ${tool})
    list(APPEND tools $<TARGET_FILE:${tool}>)
  endif()
endforeach()
if(tools)
  add_test(NAME cli.tools COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/tools.sh
                                  "${PROJECT_VERSION} (${WPG_GIT_COMMIT})" ${tools})
  set_tests_properties(cli.tools PROPERTIES TIMEOUT 300)
endif()

# The Python package (WPG_BUILD_PYTHON): the pytest suite tests/python/test_<part>.py, one ctest
# each, with Debian's python3-pytest on the interpreter the package is built for, importing the
# package from the build tree; the driver test also runs wpg-rig-sim. python.install installs the
# package with `cmake --install --component python` into a DESTDIR and imports it from there.
if(WPG_BUILD_PYTHON)
  set(python_env "PYTHONPATH=${WPG_PYTHON_PATH}" "WPG_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  if(TARGET wpg-rig-sim)
    list(APPEND python_env "WPG_RIG_SIM=$<TARGET_FILE:wpg-rig-sim>")
  endif()
  file(GLOB WPG_PYTHON_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  foreach(file IN LISTS WPG_PYTHON_TESTS)
    get_filename_component(name ${file} NAME_WE)
    string(REGEX REPLACE "^test_" "" name ${name})
    add_test(NAME python.${name}
             COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${file})
    set_tests_properties(python.${name} PROPERTIES ENVIRONMENT "${python_env}" TIMEOUT 300)
  endforeach()
  add_test(NAME python.install
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python/check_install.sh ${CMAKE_COMMAND}
                   ${PROJECT_BINARY_DIR} ${Python_EXECUTABLE} ${WPG_PYTHON_INSTALL_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/python_install)
  set_tests_properties(python.install PROPERTIES TIMEOUT 60)
endif()
