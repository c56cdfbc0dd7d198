find_package(CLI11 CONFIG REQUIRED)

add_executable(wpg-quadratic quadratic.cpp)
target_link_libraries(wpg-quadratic PRIVATE wpg::wpg wpg_warnings CLI11::CLI11)
