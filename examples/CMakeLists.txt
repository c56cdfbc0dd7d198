find_package(CLI11 CONFIG REQUIRED)

add_executable(wpg-quadratic quadratic.cpp)
target_link_libraries(wpg-quadratic PRIVATE wpg::wpg wpg_warnings CLI11::CLI11)

# wpg-carriage: learning on a rig of one's own (carriage_rig.hpp: a foil on a towing carriage).
add_executable(wpg-carriage carriage.cpp)
target_link_libraries(wpg-carriage PRIVATE wpg::wpg wpg_warnings)

add_executable(wpg-learn wpg_learn.cpp)
target_link_libraries(wpg-learn PRIVATE wpg::wpg wpg_warnings CLI11::CLI11)

# wpg-rig-sim: the plate controller emulator behind the rig protocol (docs/protocol.md).
add_executable(wpg-rig-sim wpg_rig_sim.cpp)
target_link_libraries(wpg-rig-sim PRIVATE wpg::wpg wpg_warnings CLI11::CLI11)
