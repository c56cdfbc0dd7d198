// The byte transports of the rig protocol: a descriptor handed to a Transport is owned even when
// the constructor throws, a failed listener leaks no descriptor, a signal during a TCP connect
// neither ends the wait early nor garbles the reason, and an IPv6 literal works in brackets.
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <exception>
#include <fcntl.h>
#include <filesystem>
#include <string>
#include <sys/resource.h>
#include <sys/time.h>
#include <unistd.h>
#include <vector>

#include <gtest/gtest.h>

#include <wpg/driver/transport.hpp>

namespace {

using Clock = std::chrono::steady_clock;

/// Descriptors this process has open.
long open_descriptors() {
  long n = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator("/proc/self/fd"))
    ++n;
  return n;
}

TEST(Transport, ClosesTheDescriptorItWasGivenWhenItCannotMakeItNonBlocking) {
  // An O_PATH descriptor answers F_GETFL but refuses F_SETFL with EBADF.
  const int fd = ::open("/", O_PATH | O_CLOEXEC);
  ASSERT_GE(fd, 0);
  ASSERT_GE(::fcntl(fd, F_GETFL), 0);
  try {
    wpg::Transport t(fd, "an O_PATH descriptor");
    ADD_FAILURE() << "made an O_PATH descriptor non-blocking";
  } catch (const wpg::IoError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("cannot make an O_PATH descriptor non-blocking"), std::string::npos)
        << what;
    EXPECT_NE(what.find(std::strerror(EBADF)), std::string::npos) << what;  // fcntl's errno
  }
  EXPECT_EQ(::fcntl(fd, F_GETFD), -1);  // closed (nothing else in this test opens descriptors)
  EXPECT_EQ(errno, EBADF);
}

TEST(TcpListener, AFailedListenerLeaksNoDescriptor) {
  const long before = open_descriptors();
  // 192.0.2.1 (TEST-NET-1) is no address of this host: bind fails after the socket exists.
  try {
    wpg::TcpListener listener(0, "192.0.2.1");
    ADD_FAILURE() << "bound a foreign address";
  } catch (const wpg::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot listen on tcp://192.0.2.1:0"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(open_descriptors(), before);
}

TEST(TcpListener, NoDescriptorLeftIsAnIoErrorNamingTheAddressAndTheReason) {
  // With no descriptor to spare, socket() fails after getaddrinfo() succeeded (under
  // AddressSanitizer, LeakSanitizer checks that the address list is freed on that path).
  rlimit saved{};
  ASSERT_EQ(::getrlimit(RLIMIT_NOFILE, &saved), 0);
  rlimit none = saved;
  none.rlim_cur = 0;
  ASSERT_EQ(::setrlimit(RLIMIT_NOFILE, &none), 0);
  std::exception_ptr thrown;  // looked at only once descriptors are back: UBSan's checks need some
  try {
    wpg::TcpListener listener;
  } catch (...) {
    thrown = std::current_exception();
  }
  ASSERT_EQ(::setrlimit(RLIMIT_NOFILE, &saved), 0);
  std::string what = "no exception";
  try {
    if (thrown)
      std::rethrow_exception(thrown);
  } catch (const wpg::IoError& e) {
    what = e.what();
  }
  EXPECT_NE(what.find("cannot create a socket for tcp://127.0.0.1:0"), std::string::npos) << what;
  EXPECT_NE(what.find(std::strerror(EMFILE)), std::string::npos) << what;
}

extern "C" void ignore_signal(int) {}

TEST(ConnectTcp, ASignalDuringTheConnectWaitsOutTheTimeoutAndReportsIt) {
  // A listener that never accepts: once its backlog is full the kernel drops further SYNs, so a
  // connect stays in progress until its timeout.
  wpg::TcpListener listener;
  std::vector<wpg::Transport> queued;
  bool full = false;
  for (int i = 0; i < 32 && !full; ++i) {
    try {
      queued.push_back(
          wpg::connect_tcp("127.0.0.1", listener.port(), std::chrono::milliseconds(50)));
    } catch (const wpg::IoError&) {
      full = true;
    }
  }
  ASSERT_TRUE(full) << "the backlog never filled";
  // A signal every 2 ms interrupts poll() (which a handler never restarts) many times over.
  struct sigaction action {
  }, saved{};
  action.sa_handler = ignore_signal;
  ASSERT_EQ(::sigaction(SIGALRM, &action, &saved), 0);
  const itimerval every_2ms{{0, 2000}, {0, 2000}}, off{};
  ASSERT_EQ(::setitimer(ITIMER_REAL, &every_2ms, nullptr), 0);
  const auto t0 = Clock::now();
  std::string what = "no exception";
  try {
    (void)wpg::connect_tcp("127.0.0.1", listener.port(), std::chrono::milliseconds(100));
  } catch (const wpg::IoError& e) {
    what = e.what();
  }
  const double waited = std::chrono::duration<double>(Clock::now() - t0).count();
  ::setitimer(ITIMER_REAL, &off, nullptr);
  ::sigaction(SIGALRM, &saved, nullptr);
  EXPECT_NE(what.find("cannot connect to tcp://127.0.0.1:"), std::string::npos) << what;
  EXPECT_NE(what.find(std::strerror(ETIMEDOUT)), std::string::npos) << what;
  EXPECT_GE(waited, 0.095);  // the whole timeout, not up to the first signal
  EXPECT_LT(waited, 1.0);
}

TEST(ConnectTcp, ABracketedIpv6LiteralIsAnAddressBothWays) {
  wpg::TcpListener listener(0, "::1");
  const std::string address = listener.address();
  EXPECT_EQ(address, "tcp://[::1]:" + std::to_string(listener.port()));
  const wpg::Transport client = wpg::open_transport(address, std::chrono::milliseconds(1000));
  EXPECT_TRUE(client.is_open());
  EXPECT_EQ(client.name(), address);
  EXPECT_TRUE(listener.accept(Clock::now() + std::chrono::seconds(1)).is_open());
}

}  // namespace
