# Every executable links wpg_tool: CLI11 and <wpg_tool.hpp> (--version, exit codes).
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
