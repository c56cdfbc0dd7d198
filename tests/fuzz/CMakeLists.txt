# libFuzzer targets (opt-in: -DWPG_BUILD_FUZZERS=ON, clang only). Run with scripts/run-fuzz.sh.
# fuzz_protocol: the rig protocol's decoder and parsers. The others, one per text loader
# (fuzz_loader.hpp): the checkpoint's body (the Learner's state), the optimiser, the generator,
# MockPlate's state and the trial log.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "WPG_BUILD_FUZZERS needs clang (-DCMAKE_CXX_COMPILER=clang++), "
                      "not ${CMAKE_CXX_COMPILER_ID}")
endif()
set(WPG_FUZZERS fuzz_protocol fuzz_learner_state fuzz_optimizer fuzz_generator fuzz_mock_plate
                fuzz_trial_log)
foreach(fuzzer IN LISTS WPG_FUZZERS)
  add_executable(${fuzzer} ${fuzzer}.cpp)
  target_link_libraries(${fuzzer} PRIVATE wpg::wpg)
  target_compile_options(${fuzzer} PRIVATE -Wall -Wextra -Werror
                                           -fsanitize=fuzzer,address,undefined
                                           -fno-sanitize-recover=all)
  target_link_options(${fuzzer} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
