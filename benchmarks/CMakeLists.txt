# The Google Benchmark programs (benchmarks/run_*.sh run them from the release build). The dev
# preset, the README's test command, leaves them out: no test runs them, and .ci/run builds them
# on its own.
if(WPG_BUILD_MICROBENCHMARKS)
  find_package(benchmark REQUIRED)
  file(GLOB WPG_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
  foreach(source IN LISTS WPG_BENCH_SOURCES)
    get_filename_component(name ${source} NAME_WE)
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE wpg::wpg wpg_warnings benchmark::benchmark_main
                                          Threads::Threads)
  endforeach()
  # bench_mock_plate counts allocations per flap (tests/support/allocation_counter.hpp).
  target_sources(bench_mock_plate
                 PRIVATE ${PROJECT_SOURCE_DIR}/tests/support/allocation_counter.cpp)
endif()

# MockPlate tools: the figures of docs/mock-plate.md, the optimum search, and one plate served
# over stdin/stdout for the CMA-ES comparison (benchmarks/cmaes_compare.py). Every tool is a
# wpg_add_tool (CMakeLists.txt): <wpg_tool.hpp> (the flag parser, --version, exit codes).
foreach(tool IN ITEMS mock_plate_figures mock_plate_optimum mock_plate_serve)
  wpg_add_tool(${tool} ${tool}.cpp)
endforeach()

# stroke_optimum: the best reward of each stroke parameterisation on the noise-free MockPlate
# (docs/learning.md).
wpg_add_tool(stroke_optimum stroke_optimum.cpp)

# wpg-snr-curves: SNR against sampling magnitude, the analogue of paper Fig. 4 (docs/snr.md).
wpg_add_tool(wpg-snr-curves snr_curves.cpp)

# reward_signals: the CSV behind docs/figures/reward_signals.png (docs/reward.md).
wpg_add_tool(reward_signals reward_signals.cpp)

# learning_curves: the paper's learning results (Figs. 5-7) on MockPlate (docs/learning.md).
wpg_add_tool(learning_curves learning_curves.cpp)

# stroke_waveforms: the knots and presets of SymmetricStroke (docs/guide.md) and the strokes of a
# wpg-learn log (the README figure).
wpg_add_tool(stroke_waveforms stroke_waveforms.cpp)

# Installed with wpg-learn and wpg-rig-sim (examples/CMakeLists.txt).
if(WPG_INSTALL)
  install(TARGETS wpg-snr-curves RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  set_property(GLOBAL APPEND PROPERTY WPG_INSTALLED_TOOLS wpg-snr-curves)
endif()
