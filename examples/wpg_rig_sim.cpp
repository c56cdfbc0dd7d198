// wpg-rig-sim: a plate controller emulator. It serves the rig protocol (docs/protocol.md) over
// TCP or a pseudo-terminal with a MockPlate behind it, optionally injecting faults, so that
// `wpg-learn --rig tcp://...` or `--rig serial:...` can be exercised without hardware.
#include <atomic>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include <wpg/driver.hpp>

namespace {

std::atomic<bool> g_stop{false};

extern "C" void on_signal(int) {
  g_stop.store(true);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"wpg-rig-sim: emulates the heaving plate's controller (rig protocol v" +
               std::to_string(wpg::protocol::kVersion) + ") with a MockPlate behind it."};
  std::string listen = "tcp://127.0.0.1:5555";
  std::uint64_t seed = 1;
  wpg::RigEmulatorParams p;
  app.add_option("--listen", listen,
                 "tcp://HOST:PORT (HOST required, e.g. tcp://127.0.0.1:0; PORT 0 picks one) "
                 "or pty")
      ->capture_default_str();
  app.add_option("--seed", seed, "seeds the plate as wpg-learn --seed N seeds its own")
      ->capture_default_str();
  app.add_flag("--realtime", p.realtime, "release samples on the rig's clock, not at once");
  app.add_option("--drop-rate", p.drop_rate, "probability of dropping a frame, either direction")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--corrupt-rate", p.corrupt_rate, "probability of flipping a bit in a frame")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--duplicate-rate", p.duplicate_rate, "probability of sending a frame twice")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--delay-ms", p.delay_ms, "delay before every frame sent [ms]")
      ->check(CLI::Range(0, 60000));
  app.add_option("--disconnect-after", p.disconnect_after,
                 "close the connection once after this many frames sent");
  app.add_option("--stall-after", p.stall_after,
                 "stop answering once after this many frames sent, until the host disconnects");
  app.add_option("--fault-after", p.fault_after,
                 "latch a non-recoverable hardware fault after this many frames sent");
  app.add_option("--nan-samples", p.nan_samples,
                 "probability that a sample batch holds a NaN or out-of-range sample")
      ->check(CLI::Range(0.0, 1.0));
  CLI11_PARSE(app, argc, argv);

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);
  try {
    p.plate = wpg::MockPlateParams{.seed = seed};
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
    const wpg::RigAddress a = wpg::parse_rig_address(listen);
    if (a.kind != wpg::RigAddress::Kind::tcp)
      throw wpg::InvalidArgument("--listen: expected tcp://HOST:PORT or pty (got '" + listen +
                                 "')");
    wpg::TcpListener listener(a.port, a.host_or_path);
    std::printf("wpg-rig-sim: serving on %s\n", listener.address().c_str());
    std::fflush(stdout);
    emulator.serve(listener, g_stop);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "wpg-rig-sim: %s\n", e.what());
    return 1;
  }
}
