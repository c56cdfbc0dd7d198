cmake_minimum_required(VERSION 3.21)
project(wpg VERSION 0.1.0 DESCRIPTION "Model-free policy-gradient learning on physical rigs"
        LANGUAGES CXX)

# Tests, benchmarks and examples are built only when wpg is the main project.
option(WPG_BUILD_TESTS "Build the wpg test suite" ${PROJECT_IS_TOP_LEVEL})
option(WPG_BUILD_BENCHMARKS "Build the wpg benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(WPG_BUILD_MICROBENCHMARKS
       "With the benchmarks: also the Google Benchmark programs bench_* (no test runs them)"
       ${WPG_BUILD_BENCHMARKS})
option(WPG_BUILD_EXAMPLES "Build the wpg examples and executables" ${PROJECT_IS_TOP_LEVEL})
option(WPG_BUILD_PYTHON "Build the Python package wpg (pybind11; see docs/python.md)" OFF)
option(WPG_BUILD_FUZZERS "Build the libFuzzer targets (clang only; see scripts/run-fuzz.sh)" OFF)
option(WPG_INSTALL "Generate the install rules of wpg" ${PROJECT_IS_TOP_LEVEL})
option(WPG_UNITY_BUILD_TESTS
       "Compile the test files as one translation unit (OFF: one per file, for editing a test)" ON)
option(WPG_WARNINGS_AS_ERRORS "Treat compiler warnings as errors in wpg's own targets" OFF)
option(WPG_BUILD_FIRMWARE
       "Build the rig firmware (firmware/) and test it in QEMU, if arm-none-eabi-gcc and qemu-system-arm are found"
       ${PROJECT_IS_TOP_LEVEL})

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
include(GNUInstallDirs)

add_library(wpg INTERFACE)
add_library(wpg::wpg ALIAS wpg)
target_compile_features(wpg INTERFACE cxx_std_20)
target_include_directories(wpg INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(wpg INTERFACE Eigen3::Eigen)

if(WPG_BUILD_TESTS OR WPG_BUILD_BENCHMARKS OR WPG_BUILD_EXAMPLES OR WPG_BUILD_PYTHON)
  # Warning flags for wpg's own executables; consumers of wpg::wpg never see them.
  add_library(wpg_warnings INTERFACE)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(wpg_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                                  -Wnon-virtual-dtor -Wold-style-cast)
    if(WPG_WARNINGS_AS_ERRORS)
      target_compile_options(wpg_warnings INTERFACE -Werror)
    endif()
  endif()
  set(THREADS_PREFER_PTHREAD_FLAG ON)
  find_package(Threads REQUIRED)
endif()

if(WPG_BUILD_BENCHMARKS OR WPG_BUILD_EXAMPLES)
  # wpg_tool: what every wpg executable shares, the generated header <wpg_tool.hpp> (its --version
  # line: PROJECT_VERSION and the commit configured from, the exit-code contract, the command-line
  # parser and the checks of option values). The parser is CLI11 behind a facade compiled once in
  # cmake/wpg_tool.cpp: the tools never include CLI11, which would compile it again in each.
  # The commit lives in one generated source, so a new commit recompiles that file alone.
  find_package(CLI11 CONFIG REQUIRED)
  set(WPG_GIT_COMMIT "unknown")
  find_package(Git QUIET)
  if(GIT_FOUND AND EXISTS ${PROJECT_SOURCE_DIR}/.git)  # not the commit of a repository around us
    execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short HEAD
                    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                    OUTPUT_VARIABLE commit OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET
                    RESULT_VARIABLE result)
    if(result EQUAL 0 AND commit MATCHES "^[0-9a-f]+$")
      set(WPG_GIT_COMMIT ${commit})
    endif()
  endif()
  configure_file(cmake/wpg_tool.hpp.in ${PROJECT_BINARY_DIR}/generated/wpg_tool.hpp @ONLY)
  configure_file(cmake/wpg_version.cpp.in ${PROJECT_BINARY_DIR}/generated/wpg_version.cpp @ONLY)
  add_library(wpg_tool STATIC ${PROJECT_BINARY_DIR}/generated/wpg_version.cpp cmake/wpg_tool.cpp)
  target_include_directories(wpg_tool PUBLIC ${PROJECT_BINARY_DIR}/generated)
  target_link_libraries(wpg_tool PRIVATE CLI11::CLI11 wpg_warnings)
  target_compile_features(wpg_tool PUBLIC cxx_std_20)

  # wpg_add_tool(NAME SOURCE...): a wpg executable. All of them compile with the same flags and
  # reuse one precompiled header of <wpg/wpg.hpp> and <wpg/driver.hpp>, owned by wpg_tool_pch
  # (a target of its own, so that building one tool never builds another): parsing those
  # headers and Eigen costs about 3 CPU-s per compile, loading the precompiled header about 1
  # (docs/performance.md, "Building the tests"). GCC refuses a precompiled header built with
  # other flags (-Winvalid-pch, an error with -Werror), so the flags cannot drift apart unnoticed.
  set(WPG_TOOL_LIBRARIES wpg::wpg wpg_warnings wpg_tool Threads::Threads)
  add_library(wpg_tool_pch OBJECT cmake/wpg_tool_pch.cpp)
  target_link_libraries(wpg_tool_pch PRIVATE ${WPG_TOOL_LIBRARIES})
  target_precompile_headers(wpg_tool_pch PRIVATE <wpg/wpg.hpp> <wpg/driver.hpp>)
  function(wpg_add_tool name)
    add_executable(${name} ${ARGN})
    target_link_libraries(${name} PRIVATE ${WPG_TOOL_LIBRARIES})
    target_precompile_headers(${name} REUSE_FROM wpg_tool_pch)
  endfunction()
endif()

# The rig firmware (docs/firmware.md): a separate CMake project for the arm-none-eabi toolchain,
# built as an ExternalProject when the toolchain and QEMU are found (scripts/setup.sh installs
# them); the tests then run it in qemu-system-arm against PlateDriver.
if(WPG_BUILD_FIRMWARE)
  find_program(WPG_ARM_GCC arm-none-eabi-gcc)
  find_program(WPG_QEMU_ARM qemu-system-arm)
  if(WPG_ARM_GCC AND WPG_QEMU_ARM)
    include(ExternalProject)
    set(WPG_FIRMWARE_DIR ${PROJECT_BINARY_DIR}/firmware)
    ExternalProject_Add(
      wpg_firmware
      SOURCE_DIR ${PROJECT_SOURCE_DIR}/firmware
      BINARY_DIR ${WPG_FIRMWARE_DIR}
      CMAKE_ARGS -DCMAKE_TOOLCHAIN_FILE=${PROJECT_SOURCE_DIR}/firmware/cmake/arm-none-eabi.cmake
      BUILD_ALWAYS ON
      INSTALL_COMMAND ""
      BUILD_BYPRODUCTS ${WPG_FIRMWARE_DIR}/wpg-fw-sim.elf ${WPG_FIRMWARE_DIR}/wpg-fw-board.elf)
  else()
    message(STATUS "wpg: the rig firmware is not built: it needs arm-none-eabi-gcc and "
                   "qemu-system-arm (scripts/setup.sh installs them)")
  endif()
endif()

if(WPG_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(WPG_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(WPG_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(WPG_BUILD_TESTS)  # after the executables: the tests look up which exist and which install
  enable_testing()
  add_subdirectory(tests)
endif()
if(WPG_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()

if(WPG_INSTALL)
  include(CMakePackageConfigHelpers)
  set(WPG_CMAKE_DIR ${CMAKE_INSTALL_DATADIR}/cmake/wpg)
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(TARGETS wpg EXPORT wpgTargets)
  install(EXPORT wpgTargets NAMESPACE wpg:: DESTINATION ${WPG_CMAKE_DIR})
  configure_package_config_file(cmake/wpgConfig.cmake.in ${PROJECT_BINARY_DIR}/wpgConfig.cmake
                                INSTALL_DESTINATION ${WPG_CMAKE_DIR})
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/wpgConfigVersion.cmake
                                   COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES ${PROJECT_BINARY_DIR}/wpgConfig.cmake ${PROJECT_BINARY_DIR}/wpgConfigVersion.cmake
          DESTINATION ${WPG_CMAKE_DIR})
  install(FILES LICENSE README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/wpg)
endif()
