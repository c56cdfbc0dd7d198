// The rig firmware (firmware/, docs/firmware.md) run in QEMU for a test: its UART0 served on a
// loopback TCP port, so that PlateDriver talks to it as to a rig, and its UART1 (the console's
// telemetry) written to a file.
#pragma once

#include <arpa/inet.h>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <netinet/in.h>
#include <string>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

#include <gtest/gtest.h>

#include "temp_dir.hpp"

namespace wpg::testing {

/// qemu-system-arm -M lm3s6965evb running the firmware image; killed (SIGKILL) when destroyed,
/// and with the test program if that dies first. The image is the one the build puts beside the
/// test program (build/<preset>/firmware/wpg-fw-sim.elf, tests/CMakeLists.txt), QEMU the
/// qemu-system-arm on PATH.
class QemuFirmware {
 public:
  /// Whether the firmware and QEMU are there; the firmware's tests skip without them.
  static bool available() { return std::filesystem::exists(image()) && !qemu().empty(); }

  /// How QEMU keeps the emulated time.
  enum class Clock {
    /// The host's: the 1 kHz tick keeps real time, as the rig's would (the tests' default).
    real_time,
    /// -icount shift=4: one instruction is 16 ns of emulated time, so the SysTick counts of the
    /// loop measure its instructions (0.8 counts each) and not the host's speed; the emulated
    /// clock then runs behind the host's (docs/performance.md, "Rig firmware").
    instructions,
  };

  /// Boots the firmware and waits (at most 10 s) for its banner on the console.
  explicit QemuFirmware(Clock clock = Clock::real_time) {
    m_console =
        std::filesystem::temp_directory_path() /
        ("wpg_fw_" + std::to_string(::getpid()) + "_" + std::to_string(++s_count) + ".console");
    std::filesystem::remove(m_console);
    m_port = free_port();
    const std::string serial0 =
        "tcp:127.0.0.1:" + std::to_string(m_port) + ",server=on,wait=off,nodelay=on";
    const std::string serial1 = "file:" + m_console.string();
    std::vector<std::string> args = {qemu(),           "-M",       "lm3s6965evb", "-display",
                                     "none",           "-monitor", "none",        "-kernel",
                                     image().string(), "-serial",  serial0,       "-serial",
                                     serial1};
    if (clock == Clock::instructions)
      args.insert(args.end(), {"-icount", "shift=4"});
    m_pid = ::fork();
    if (m_pid == 0) {
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      std::vector<char*> argv;
      for (auto& a : args)
        argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    for (int i = 0; i < 1000 && console().find("wpg-fw:") == std::string::npos; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (console().find("wpg-fw:") == std::string::npos)
      ADD_FAILURE() << "the firmware did not boot in QEMU within 10 s";
  }
  ~QemuFirmware() {
    ::kill(m_pid, SIGKILL);
    ::waitpid(m_pid, nullptr, 0);
    std::filesystem::remove(m_console);
  }
  QemuFirmware(const QemuFirmware&) = delete;
  QemuFirmware& operator=(const QemuFirmware&) = delete;

  /// tcp://127.0.0.1:PORT, the firmware's UART0.
  std::string address() const { return "tcp://127.0.0.1:" + std::to_string(m_port); }
  /// All the console said so far.
  std::string console() const { return read(m_console); }
  /// The value of `key` in the console's last complete telemetry line ("wpg-fw ticks=..."), or
  /// -1 if there is none yet.
  long long telemetry(const std::string& key) const {
    const std::string text = console();
    const auto end = text.rfind('\n');
    if (end == std::string::npos)
      return -1;
    const auto begin = text.rfind("wpg-fw ", end);
    const auto at = text.find(" " + key + "=", begin);
    if (begin == std::string::npos || at == std::string::npos || at > end)
      return -1;
    return std::stoll(text.substr(at + key.size() + 2));
  }

 private:
  static std::filesystem::path image() {
    return std::filesystem::read_symlink("/proc/self/exe").parent_path().parent_path() /
           "firmware" / "wpg-fw-sim.elf";
  }
  /// qemu-system-arm on PATH, or "".
  static std::string qemu() {
    const char* path = std::getenv("PATH");
    std::string dirs = path != nullptr ? path : "";
    for (std::size_t at = 0; at <= dirs.size();) {
      const std::size_t end = std::min(dirs.find(':', at), dirs.size());
      const auto candidate = std::filesystem::path(dirs.substr(at, end - at)) / "qemu-system-arm";
      if (end > at && ::access(candidate.c_str(), X_OK) == 0)
        return candidate.string();
      at = end + 1;
    }
    return "";
  }

  /// A loopback port nobody listens on now.
  static int free_port() {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t size = sizeof a;
    if (::bind(fd, reinterpret_cast<sockaddr*>(&a), size) != 0 ||
        ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &size) != 0)
      ADD_FAILURE() << "no free loopback port";
    ::close(fd);
    return ntohs(a.sin_port);
  }

  static inline int s_count = 0;
  std::filesystem::path m_console;
  int m_port = 0;
  pid_t m_pid = -1;
};

}  // namespace wpg::testing
