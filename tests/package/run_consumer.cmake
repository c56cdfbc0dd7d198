# Builds and runs tests/package/consumer against wpg in one of three ways (MODE):
#   find_package      install wpg into WORK_DIR/prefix, then find_package(wpg CONFIG REQUIRED)
#   add_subdirectory  add_subdirectory(<wpg source>)
#   fetch_content     FetchContent_Declare(wpg SOURCE_DIR <wpg source>), no download
# Modelled on nlohmann/json's tests/cmake_import. In find_package mode it also runs the tools
# installed into WORK_DIR/prefix/BINDIR: TOOLS (comma-separated, may be empty) must each print
# "TOOL VERSION_LINE" for --version, and wpg-learn must learn 5 trials from there.
foreach(var WPG_SOURCE_DIR WPG_BINARY_DIR WORK_DIR MODE GENERATOR CXX_COMPILER)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "run_consumer.cmake: -D${var}=... is required")
  endif()
endforeach()

function(run)
  execute_process(COMMAND ${ARGV} RESULT_VARIABLE result)
  if(NOT result EQUAL 0)
    string(REPLACE ";" " " command "${ARGV}")
    message(FATAL_ERROR "package test (${MODE}): '${command}' failed with ${result}")
  endif()
endfunction()

# Runs the tools installed into ${prefix}/${BINDIR} from there.
function(check_installed_tools prefix)
  string(REPLACE "," ";" tools "${TOOLS}")
  foreach(tool IN LISTS tools)
    set(program ${prefix}/${BINDIR}/${tool})
    if(NOT EXISTS ${program})
      message(FATAL_ERROR "package test (${MODE}): ${tool} is not installed in ${prefix}/${BINDIR}")
    endif()
    execute_process(COMMAND ${program} --version RESULT_VARIABLE result OUTPUT_VARIABLE out
                    OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(NOT result EQUAL 0 OR NOT out STREQUAL "${tool} ${VERSION_LINE}")
      message(FATAL_ERROR "package test (${MODE}): '${program} --version' exited with ${result} "
                          "and printed '${out}', expected '${tool} ${VERSION_LINE}'")
    endif()
    if(tool STREQUAL "wpg-learn")
      run(${program} --trials 5 --log ${WORK_DIR}/learn/log.csv --quiet)
      file(STRINGS ${WORK_DIR}/learn/log.csv lines)
      list(LENGTH lines count)
      if(NOT count EQUAL 6)
        message(FATAL_ERROR "package test (${MODE}): the installed wpg-learn wrote ${count} lines "
                            "into ${WORK_DIR}/learn/log.csv, expected a header and 5 trials")
      endif()
    endif()
  endforeach()
  if(tools)
    list(JOIN tools ", " names)
    message(STATUS "package test (${MODE}): the installed ${names} ran")
  endif()
endfunction()

file(REMOVE_RECURSE ${WORK_DIR})
set(configure_args -S ${WPG_SOURCE_DIR}/tests/package/consumer -B ${WORK_DIR}/build
    -G ${GENERATOR} -DCMAKE_CXX_COMPILER=${CXX_COMPILER} -DWPG_CONSUME=${MODE}
    -DWPG_SOURCE_DIR=${WPG_SOURCE_DIR})
if(MODE STREQUAL "find_package")
  run(${CMAKE_COMMAND} --install ${WPG_BINARY_DIR} --prefix ${WORK_DIR}/prefix)
  check_installed_tools(${WORK_DIR}/prefix)
  list(APPEND configure_args -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix)
endif()
run(${CMAKE_COMMAND} ${configure_args})
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run(${WORK_DIR}/build/wpg_consumer)
