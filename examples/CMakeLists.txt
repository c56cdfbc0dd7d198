# Every executable is a wpg_add_tool: <wpg_tool.hpp> (the flag parser, --version, exit codes).
wpg_add_tool(wpg-quadratic quadratic.cpp)

# wpg-carriage: learning on a rig of one's own (carriage_rig.hpp: a foil on a towing carriage).
wpg_add_tool(wpg-carriage carriage.cpp)

wpg_add_tool(wpg-learn wpg_learn.cpp)

# wpg-rig-sim: the plate controller emulator behind the rig protocol (docs/protocol.md).
wpg_add_tool(wpg-rig-sim wpg_rig_sim.cpp)

# The user's tools go into <prefix>/bin with the library (wpg-snr-curves: benchmarks/); the
# package test runs them from there (WPG_INSTALLED_TOOLS, tests/CMakeLists.txt).
if(WPG_INSTALL)
  install(TARGETS wpg-learn wpg-rig-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  set_property(GLOBAL APPEND PROPERTY WPG_INSTALLED_TOOLS wpg-learn wpg-rig-sim)
endif()
