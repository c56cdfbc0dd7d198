# libFuzzer targets (opt-in: -DWPG_BUILD_FUZZERS=ON, clang only). Run with scripts/run-fuzz.sh.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "WPG_BUILD_FUZZERS needs clang (-DCMAKE_CXX_COMPILER=clang++), "
                      "not ${CMAKE_CXX_COMPILER_ID}")
endif()
add_executable(fuzz_protocol fuzz_protocol.cpp)
target_link_libraries(fuzz_protocol PRIVATE wpg::wpg)
target_compile_options(fuzz_protocol PRIVATE -Wall -Wextra -Werror -fsanitize=fuzzer,address,undefined
                                             -fno-sanitize-recover=all)
target_link_options(fuzz_protocol PRIVATE -fsanitize=fuzzer,address,undefined)
