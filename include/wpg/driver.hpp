/// @file
/// @brief The opt-in umbrella of the driver wing: PlateDriver, RigEmulator, RigLink, the
/// transports and the rig protocol (docs/protocol.md).
///
/// It needs POSIX (sockets, termios, poll), which is why <wpg/wpg.hpp>, the portable umbrella,
/// does not include it. Include both to drive a rig:
/// @code
/// #include <wpg/driver.hpp>
/// #include <wpg/wpg.hpp>
/// @endcode
#pragma once

#include <wpg/driver/plate_driver.hpp>
#include <wpg/driver/protocol.hpp>
#include <wpg/driver/rig_emulator.hpp>
#include <wpg/driver/rig_link.hpp>
#include <wpg/driver/transport.hpp>
