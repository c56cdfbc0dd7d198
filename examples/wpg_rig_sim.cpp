// wpg-rig-sim: a plate controller emulator. It serves the rig protocol (docs/protocol.md) over
// TCP or a pseudo-terminal with a MockPlate behind it, optionally injecting faults, so that
// `wpg-learn --rig tcp://...` or `--rig serial:...` can be exercised without hardware. It serves
// one client at a time (another is told "busy"), drops a client idle for --idle-timeout-ms, obeys
// SIGINT and SIGTERM within a second whatever the client does, and warns when it listens beyond
// loopback. A bad flag or --listen address is exit code 2, a listener that cannot start 1
// (wpg_tool.hpp).
#include <atomic>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <string>

#include "wpg_tool.hpp"
#include <wpg/driver.hpp>

namespace {

std::atomic<bool> g_stop{false};

extern "C" void on_signal(int) {
  g_stop.store(true);
}

}  // namespace

int main(int argc, char** argv) {
  wpg_tool::App app{"wpg-rig-sim: emulates the heaving plate's controller (rig protocol v" +
                    std::to_string(wpg::protocol::kVersion) + ") with a MockPlate behind it."};
  app.describe(
      "wpg-rig-sim",
      {"wpg-rig-sim --listen tcp://127.0.0.1:5555   # then: wpg-learn --rig tcp://127.0.0.1:5555",
       "wpg-rig-sim --listen pty --realtime         # prints the serial:PATH to pass as --rig",
       "wpg-rig-sim --listen tcp://127.0.0.1:0 --drop-rate 0.01 --fault-after 300"});
  std::string listen = "tcp://127.0.0.1:5555";
  std::uint64_t seed = 1;
  wpg::RigEmulatorParams p;
  app.add_option("--listen", listen,
                 "tcp://HOST:PORT (HOST required, e.g. tcp://127.0.0.1:0 or tcp://[::1]:0; PORT 0 "
                 "picks one) "
                 "or pty")
      ->capture_default_str();
  app.add_option("--seed", seed, "seeds the plate as wpg-learn --seed N seeds its own")
      ->check(wpg_tool::whole<std::uint64_t>(0))
      ->capture_default_str();
  app.add_flag("--realtime", p.realtime, "release samples on the rig's clock, not at once");
  app.add_option("--drop-rate", p.drop_rate, "probability of dropping a frame, either direction")
      ->check(wpg_tool::probability())
      ->capture_default_str();
  app.add_option("--corrupt-rate", p.corrupt_rate, "probability of flipping a bit in a frame")
      ->check(wpg_tool::probability())
      ->capture_default_str();
  app.add_option("--duplicate-rate", p.duplicate_rate, "probability of sending a frame twice")
      ->check(wpg_tool::probability())
      ->capture_default_str();
  app.add_option("--delay-ms", p.delay_ms, "delay before every frame sent [ms]")
      ->check(wpg_tool::whole(0, 60000))
      ->capture_default_str();
  app.add_option("--disconnect-after", p.disconnect_after,
                 "close the connection once after this many frames sent (0: never)")
      ->check(wpg_tool::whole<std::uint64_t>(0))
      ->capture_default_str();
  app.add_option("--stall-after", p.stall_after,
                 "stop answering once after this many frames sent, until the host disconnects "
                 "(0: never)")
      ->check(wpg_tool::whole<std::uint64_t>(0))
      ->capture_default_str();
  app.add_option("--fault-after", p.fault_after,
                 "latch a non-recoverable hardware fault after this many frames sent (0: never)")
      ->check(wpg_tool::whole<std::uint64_t>(0))
      ->capture_default_str();
  app.add_option("--nan-samples", p.nan_samples,
                 "probability that a sample batch holds a NaN or out-of-range sample")
      ->check(wpg_tool::probability())
      ->capture_default_str();
  app.add_option("--idle-timeout-ms", p.idle_timeout_ms,
                 "disconnect a TCP client that sends nothing for this long [ms]")
      ->check(wpg_tool::whole(1, 86400000))
      ->capture_default_str();
  wpg::RigAddress address;  // of --listen tcp://HOST:PORT
  try {
    app.parse(argc, argv);
    if (listen != "pty") {
      try {
        address = wpg::parse_rig_address(listen);
      } catch (const wpg::InvalidArgument& e) {
        throw wpg::InvalidArgument("--listen: expected tcp://HOST:PORT or pty; " +
                                   std::string(e.what()));
      }
      if (address.kind != wpg::RigAddress::Kind::tcp)
        throw wpg::InvalidArgument("--listen: expected tcp://HOST:PORT or pty (got '" + listen +
                                   "')");
    }
    p.plate = wpg::MockPlateParams{.seed = seed};
    p.validate();
  } catch (const wpg_tool::Exit& e) {
    return e.code;
  } catch (const wpg::InvalidArgument& e) {
    std::fprintf(stderr, "wpg-rig-sim: %s\n", e.what());
    return 2;
  }

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);
  try {
    wpg::RigEmulator emulator(p);
    if (listen == "pty") {
      wpg::Pty pty = wpg::open_pty();
      std::printf("wpg-rig-sim: serving on serial:%s\n", pty.path.c_str());
      std::fflush(stdout);
      wpg::RigLink link(std::move(pty.master));
      while (!g_stop.load())
        emulator.serve(link, g_stop);
      return 0;
    }
    wpg::TcpListener listener(address.port, address.host_or_path);
    std::printf("wpg-rig-sim: serving on %s\n", listener.address().c_str());
    std::fflush(stdout);
    if (!listener.loopback())
      std::fprintf(stderr,
                   "wpg-rig-sim: warning: %s is reachable from other machines, and the rig "
                   "protocol has no authentication: anyone there can drive the rig; listen on "
                   "tcp://127.0.0.1:PORT unless that is meant\n",
                   listener.address().c_str());
    emulator.serve(listener, g_stop);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "wpg-rig-sim: %s\n", e.what());
    return 1;
  }
}
