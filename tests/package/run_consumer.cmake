# Builds and runs tests/package/consumer against wpg in one of three ways (MODE):
#   find_package      install wpg into WORK_DIR/prefix, then find_package(wpg CONFIG REQUIRED)
#   add_subdirectory  add_subdirectory(<wpg source>)
#   fetch_content     FetchContent_Declare(wpg SOURCE_DIR <wpg source>), no download
# Modelled on nlohmann/json's tests/cmake_import.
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

file(REMOVE_RECURSE ${WORK_DIR})
set(configure_args -S ${WPG_SOURCE_DIR}/tests/package/consumer -B ${WORK_DIR}/build
    -G ${GENERATOR} -DCMAKE_CXX_COMPILER=${CXX_COMPILER} -DWPG_CONSUME=${MODE}
    -DWPG_SOURCE_DIR=${WPG_SOURCE_DIR})
if(MODE STREQUAL "find_package")
  run(${CMAKE_COMMAND} --install ${WPG_BINARY_DIR} --prefix ${WORK_DIR}/prefix)
  list(APPEND configure_args -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix)
endif()
run(${CMAKE_COMMAND} ${configure_args})
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run(${WORK_DIR}/build/wpg_consumer)
