# Every executable links wpg_tool: <wpg_tool.hpp> (the flag parser, --version, exit codes).
add_executable(wpg-quadratic quadratic.cpp)
target_link_libraries(wpg-quadratic PRIVATE wpg::wpg wpg_warnings wpg_tool)

# wpg-carriage: learning on a rig of one's own (carriage_rig.hpp: a foil on a towing carriage).
add_executable(wpg-carriage carriage.cpp)
target_link_libraries(wpg-carriage PRIVATE wpg::wpg wpg_warnings wpg_tool)

add_executable(wpg-learn wpg_learn.cpp)
target_link_libraries(wpg-learn PRIVATE wpg::wpg wpg_warnings wpg_tool)

# wpg-rig-sim: the plate controller emulator behind the rig protocol (docs/protocol.md).
add_executable(wpg-rig-sim wpg_rig_sim.cpp)
target_link_libraries(wpg-rig-sim PRIVATE wpg::wpg wpg_warnings wpg_tool)

# The user's tools go into <prefix>/bin with the library (wpg-snr-curves: benchmarks/); the
# package test runs them from there (WPG_INSTALLED_TOOLS, tests/CMakeLists.txt).
if(WPG_INSTALL)
  install(TARGETS wpg-learn wpg-rig-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  set_property(GLOBAL APPEND PROPERTY WPG_INSTALLED_TOOLS wpg-learn wpg-rig-sim)
endif()
