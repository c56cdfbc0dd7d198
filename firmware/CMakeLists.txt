# The rig firmware (docs/firmware.md), a project of its own for the arm-none-eabi toolchain
# (cmake/arm-none-eabi.cmake). The main build drives it as an ExternalProject when the toolchain
# and qemu-system-arm are found.
cmake_minimum_required(VERSION 3.21)
project(wpg_firmware LANGUAGES C)

find_program(FW_SIZE arm-none-eabi-size REQUIRED)
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_C_FLAGS_RELEASE "-O2")

# Freestanding, no C library, no heap: -nostdlib links libgcc alone (soft-float doubles and the
# 64-bit integer helpers), and startup.c brings the memcpy/memset/memmove the compiler may call.
set(FW_COMPILE_OPTIONS -ffreestanding -ffunction-sections -fdata-sections -Wall -Wextra
                       -Wpedantic -Wshadow -Wconversion -Wdouble-promotion -Werror -g)

set(FW_SOURCES src/startup.c src/main.c src/hal_mcu.c src/control.c src/rig.c src/wire.c
               src/text.c)

# wpg-fw-sim: the simulated plant behind the HAL, for QEMU's lm3s6965evb (tested);
# wpg-fw-board: the real peripherals (compiled, not tested here).
foreach(variant IN ITEMS sim board)
  set(target wpg-fw-${variant})
  add_executable(${target} ${FW_SOURCES} src/plant_${variant}.c)
  set_target_properties(${target} PROPERTIES SUFFIX .elf)
  target_compile_options(${target} PRIVATE ${FW_COMPILE_OPTIONS})
  target_link_options(${target} PRIVATE -nostdlib -T${CMAKE_CURRENT_SOURCE_DIR}/lm3s6965.ld
                      -Wl,--gc-sections -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/${target}.map)
  target_link_libraries(${target} PRIVATE gcc)
  set_target_properties(${target} PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lm3s6965.ld)
  # No heap, checked: the link must hold no allocator symbol; and the footprint, printed.
  add_custom_command(
    TARGET ${target} POST_BUILD
    COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DELF=$<TARGET_FILE:${target}>
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_no_heap.cmake
    COMMAND ${FW_SIZE} $<TARGET_FILE:${target}>
    VERBATIM)
endforeach()
