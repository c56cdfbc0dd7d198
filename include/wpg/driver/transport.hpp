/// @file
/// @brief Byte transports for the rig protocol, POSIX only: TCP (loopback by default, with
/// TCP_NODELAY) and raw termios serial lines, which also work on pseudo-terminals. Every read and
/// write takes a deadline: nothing blocks forever.
#pragma once

#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <fcntl.h>
#include <memory>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <span>
#include <string>
#include <string_view>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>
#include <utility>

#include <wpg/core/error.hpp>

namespace wpg {

using SteadyClock = std::chrono::steady_clock;

namespace detail {

/// Milliseconds from now to `deadline`, clamped to [0, 2^31).
inline int ms_until(SteadyClock::time_point deadline) noexcept {
  const auto left =
      std::chrono::ceil<std::chrono::milliseconds>(deadline - SteadyClock::now()).count();
  return left <= 0 ? 0 : left > 0x7fffffff ? 0x7fffffff : static_cast<int>(left);
}

/// A getaddrinfo() result list, freed with freeaddrinfo() on every path.
struct AddrInfoDeleter {
  void operator()(addrinfo* list) const noexcept { ::freeaddrinfo(list); }
};
using AddrInfoList = std::unique_ptr<addrinfo, AddrInfoDeleter>;

/// Resolves `host:port` with `hints`; throws IoError naming `where` if that fails.
inline AddrInfoList resolve(const std::string& host, std::uint16_t port, const addrinfo& hints,
                            const std::string& where) {
  addrinfo* found = nullptr;
  if (const int e = ::getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found))
    throw IoError("cannot resolve " + where + ": " + ::gai_strerror(e));
  return AddrInfoList(found);
}

/// `tcp://HOST:PORT`, with an IPv6 literal in brackets (`tcp://[::1]:PORT`), as
/// parse_rig_address() reads it back.
inline std::string tcp_address(const std::string& host, std::uint16_t port) {
  const bool ipv6 = host.find(':') != std::string::npos;
  return "tcp://" + (ipv6 ? "[" + host + "]" : host) + ":" + std::to_string(port);
}

}  // namespace detail

/// Result of a transport read or write.
enum class IoStatus {
  ok,       ///< some bytes moved (read) or all of them (write)
  timeout,  ///< the deadline passed first
  closed,   ///< the peer closed the link, or it failed
};

/// A bidirectional byte stream over a file descriptor it owns: a connected TCP socket, a serial
/// line, or the master side of a pseudo-terminal. Movable, not copyable.
class Transport {
 public:
  Transport() = default;
  /// Takes ownership of `fd` and makes it non-blocking; `name` describes it in messages. Throws
  /// IoError if `fd` cannot be made non-blocking, having closed it.
  Transport(int fd, std::string name) : m_fd(fd), m_name(std::move(name)) {
    const int flags = ::fcntl(m_fd, F_GETFL);
    if (flags < 0 || ::fcntl(m_fd, F_SETFL, flags | O_NONBLOCK) < 0) {
      const int error = errno;
      close();
      errno = error;
      detail::fail_errno("cannot make " + m_name + " non-blocking");
    }
  }
  Transport(Transport&& other) noexcept
      : m_fd(std::exchange(other.m_fd, -1)), m_name(std::move(other.m_name)) {}
  Transport& operator=(Transport&& other) noexcept {
    if (this != &other) {
      close();
      m_fd = std::exchange(other.m_fd, -1);
      m_name = std::move(other.m_name);
    }
    return *this;
  }
  Transport(const Transport&) = delete;
  Transport& operator=(const Transport&) = delete;
  ~Transport() { close(); }

  bool is_open() const noexcept { return m_fd >= 0; }
  const std::string& name() const noexcept { return m_name; }
  int fd() const noexcept { return m_fd; }
  void close() noexcept {
    if (m_fd >= 0)
      ::close(m_fd);
    m_fd = -1;
  }

  /// True if a read would not block: bytes are waiting, or the peer closed or the link failed.
  bool readable() const noexcept {
    pollfd p{m_fd, POLLIN, 0};
    return m_fd >= 0 && ::poll(&p, 1, 0) > 0;
  }

  /// Reads at most out.size() bytes, waiting until `deadline` for the first; `got` receives the
  /// count.
  IoStatus read_some(std::span<std::uint8_t> out, std::size_t& got,
                     SteadyClock::time_point deadline) noexcept {
    got = 0;
    if (m_fd < 0)
      return IoStatus::closed;
    for (;;) {
      const ssize_t n = ::read(m_fd, out.data(), out.size());
      if (n > 0) {
        got = static_cast<std::size_t>(n);
        return IoStatus::ok;
      }
      if (n == 0)
        return IoStatus::closed;
      if (errno == EINTR)
        continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK)
        return IoStatus::closed;
      if (SteadyClock::now() >= deadline)
        return IoStatus::timeout;
      const IoStatus s = wait(POLLIN, deadline);
      if (s != IoStatus::ok)
        return s;
    }
  }

  /// Writes all of `data` by `deadline`.
  IoStatus write_all(std::span<const std::uint8_t> data,
                     SteadyClock::time_point deadline) noexcept {
    if (m_fd < 0)
      return IoStatus::closed;
    while (!data.empty()) {
      const ssize_t n = send_or_write(m_fd, data);
      if (n > 0) {
        data = data.subspan(static_cast<std::size_t>(n));
        continue;
      }
      if (n < 0 && errno == EINTR)
        continue;
      if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK)
        return IoStatus::closed;
      if (SteadyClock::now() >= deadline)
        return IoStatus::timeout;
      const IoStatus s = wait(POLLOUT, deadline);
      if (s != IoStatus::ok)
        return s;
    }
    return IoStatus::ok;
  }

 private:
  /// send() without SIGPIPE on sockets, write() on anything else.
  static ssize_t send_or_write(int fd, std::span<const std::uint8_t> data) noexcept {
    const ssize_t n = ::send(fd, data.data(), data.size(), MSG_NOSIGNAL);
    if (n < 0 && errno == ENOTSOCK)
      return ::write(fd, data.data(), data.size());
    return n;
  }

  IoStatus wait(short events, SteadyClock::time_point deadline) const noexcept {
    for (;;) {
      pollfd p{m_fd, events, 0};
      const int r = ::poll(&p, 1, detail::ms_until(deadline));
      if (r > 0) {
        const bool hung_up = (p.revents & POLLHUP) != 0 && (p.revents & events) == 0;
        return hung_up || (p.revents & (POLLERR | POLLNVAL)) != 0 ? IoStatus::closed : IoStatus::ok;
      }
      if (r == 0)
        return IoStatus::timeout;
      if (errno != EINTR)
        return IoStatus::closed;
    }
  }

  int m_fd = -1;
  std::string m_name;
};

/// Connects to `host:port` over TCP with TCP_NODELAY, giving up after `timeout`. Throws IoError
/// naming the address and the reason.
inline Transport connect_tcp(const std::string& host, std::uint16_t port,
                             std::chrono::milliseconds timeout) {
  const std::string where = detail::tcp_address(host, port);
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  const detail::AddrInfoList found = detail::resolve(host, port, hints, where);
  const auto deadline = SteadyClock::now() + timeout;
  std::string reason = "no address";
  for (const addrinfo* a = found.get(); a != nullptr; a = a->ai_next) {
    const int fd =
        ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC | SOCK_NONBLOCK, a->ai_protocol);
    if (fd < 0) {
      reason = std::strerror(errno);
      continue;
    }
    Transport t(fd, where);
    int r = ::connect(fd, a->ai_addr, a->ai_addrlen);
    if (r < 0 && errno == EINPROGRESS) {
      pollfd p{fd, POLLOUT, 0};
      do  // a signal is no reason to give up: wait again for what is left of the timeout
        r = ::poll(&p, 1, detail::ms_until(deadline));
      while (r < 0 && errno == EINTR);
      int error = r < 0 ? errno : r == 0 ? ETIMEDOUT : 0;
      socklen_t len = sizeof error;
      if (r > 0 && ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &error, &len) < 0)
        error = errno;
      r = error == 0 ? 0 : -1;
      errno = error;
    }
    if (r == 0) {
      const int one = 1;
      ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
      return t;
    }
    reason = std::strerror(errno);
  }
  throw IoError("cannot connect to " + where + ": " + reason);
}

/// The termios speed constant of `baud`; throws InvalidArgument for an unsupported rate.
inline speed_t serial_speed(long baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 921600:
      return B921600;
    case 1000000:
      return B1000000;
    case 2000000:
      return B2000000;
    case 3000000:
      return B3000000;
    case 4000000:
      return B4000000;
    default:
      detail::fail("serial", "baud rate",
                   "one of 9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600, 1000000, "
                   "2000000, 3000000, 4000000",
                   baud);
  }
}

/// Puts the terminal `fd` in raw 8N1 mode at `speed`, without flow control, and discards any
/// pending input.
inline void make_raw(int fd, speed_t speed, const std::string& name) {
  termios tio{};
  if (::tcgetattr(fd, &tio) < 0)
    detail::fail_errno("cannot read the terminal settings of " + name);
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS | CSTOPB | PARENB);
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 1;  // with O_NONBLOCK: EAGAIN when empty, not a 0 that reads as end of file
  tio.c_cc[VTIME] = 0;
  ::cfsetispeed(&tio, speed);
  ::cfsetospeed(&tio, speed);
  if (::tcsetattr(fd, TCSANOW, &tio) < 0)
    detail::fail_errno("cannot set raw mode on " + name);
  ::tcflush(fd, TCIFLUSH);
}

/// Opens the serial line (or pty slave) `path` in raw mode at `baud`. Throws InvalidArgument for
/// an unsupported `baud` (see serial_speed()), IoError if the line cannot be opened or set up.
inline Transport open_serial(const std::string& path, long baud = 115200) {
  const speed_t speed = serial_speed(baud);
  const std::string where = "serial:" + path;
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0)
    detail::fail_errno("cannot open " + where);
  Transport t(fd, where);
  make_raw(fd, speed, where);
  return t;
}

/// A parsed rig address: `tcp://HOST:PORT` (an IPv6 literal in brackets, `tcp://[::1]:PORT`;
/// `host_or_path` holds it without them) or `serial:PATH[@BAUD]`.
struct RigAddress {
  enum class Kind { tcp, serial } kind = Kind::tcp;
  std::string host_or_path;
  std::uint16_t port = 0;
  long baud = 115200;
};

/// Parses a rig address (see RigAddress); throws InvalidArgument saying which forms are accepted.
inline RigAddress parse_rig_address(std::string_view text) {
  const auto bad = [&](const char* why) {
    detail::fail("rig address", "'" + std::string(text) + "'",
                 std::string("tcp://HOST:PORT or serial:PATH[@BAUD] (") + why + ")", text);
  };
  RigAddress a;
  const auto number = [&](std::string_view digits, long min, long max) {
    if (digits.empty() || digits.size() > 9)
      bad("expected a number");
    long v = 0;
    for (char c : digits) {
      if (c < '0' || c > '9')
        bad("expected a number");
      v = v * 10 + (c - '0');
    }
    if (v < min || v > max)
      bad("number out of range");
    return v;
  };
  if (text.starts_with("tcp://")) {
    const std::string_view rest = text.substr(6);
    const bool bracketed = rest.starts_with('[');  // an IPv6 literal
    const std::size_t open = bracketed ? 1 : 0;    // the bracket on either side of HOST
    const auto colon = bracketed ? rest.find("]:") : rest.rfind(':');
    if (colon == std::string_view::npos || colon <= open)
      bad(bracketed ? "missing [HOST] or :PORT" : "missing HOST or :PORT");
    const std::string_view host = rest.substr(open, colon - open);
    if (!bracketed && host.find(':') != std::string_view::npos)
      bad("an IPv6 address goes in brackets: tcp://[::1]:PORT");
    a.kind = RigAddress::Kind::tcp;
    a.host_or_path = std::string(host);
    const std::size_t port_at = colon + open + 1;
    a.port = static_cast<std::uint16_t>(number(rest.substr(port_at), 0, 65535));
  } else if (text.starts_with("serial:")) {
    const std::string_view rest = text.substr(7);
    const auto at = rest.rfind('@');
    a.kind = RigAddress::Kind::serial;
    a.host_or_path = std::string(rest.substr(0, at));
    if (a.host_or_path.empty())
      bad("missing PATH");
    if (at != std::string_view::npos)
      a.baud = number(rest.substr(at + 1), 1, 100000000);
  } else {
    bad("unknown scheme");
  }
  return a;
}

/// Opens the transport named by `address` (see parse_rig_address()).
inline Transport open_transport(std::string_view address, std::chrono::milliseconds timeout) {
  const RigAddress a = parse_rig_address(address);
  return a.kind == RigAddress::Kind::tcp ? connect_tcp(a.host_or_path, a.port, timeout)
                                         : open_serial(a.host_or_path, a.baud);
}

/// A listening TCP socket, bound to loopback unless another host is given.
class TcpListener {
 public:
  /// Binds `host:port` (port 0 picks a free one). Throws IoError.
  explicit TcpListener(std::uint16_t port = 0, const std::string& host = "127.0.0.1") {
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
    const std::string where = detail::tcp_address(host, port);
    const detail::AddrInfoList found = detail::resolve(host, port, hints, where);
    const int fd = ::socket(found->ai_family, found->ai_socktype | SOCK_CLOEXEC, 0);
    if (fd < 0)
      detail::fail_errno("cannot create a socket for " + where);
    m_socket = Transport(fd, where);
    const int one = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (::bind(fd, found->ai_addr, found->ai_addrlen) < 0 || ::listen(fd, 4) < 0)
      detail::fail_errno("cannot listen on " + where);
    sockaddr_storage addr{};
    socklen_t len = sizeof addr;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
    m_port = ntohs(addr.ss_family == AF_INET6 ? reinterpret_cast<sockaddr_in6*>(&addr)->sin6_port
                                              : reinterpret_cast<sockaddr_in*>(&addr)->sin_port);
    m_loopback = is_loopback(addr);
    m_host = host;
  }

  std::uint16_t port() const noexcept { return m_port; }
  /// True if it is bound to a loopback address (127.0.0.0/8 or ::1), which no other machine can
  /// reach; false for 0.0.0.0, :: or an interface's address.
  bool loopback() const noexcept { return m_loopback; }
  /// The address a client passes to open_transport().
  std::string address() const { return detail::tcp_address(m_host, m_port); }

  /// Waits until `deadline` for a client; returns a closed Transport on timeout.
  Transport accept(SteadyClock::time_point deadline) {
    pollfd p{m_socket.fd(), POLLIN, 0};
    if (::poll(&p, 1, detail::ms_until(deadline)) <= 0)
      return {};
    const int fd = ::accept4(m_socket.fd(), nullptr, nullptr, SOCK_CLOEXEC);
    if (fd < 0)
      return {};
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    return Transport(fd, "tcp client of " + address());
  }

 private:
  static bool is_loopback(const sockaddr_storage& addr) noexcept {
    if (addr.ss_family == AF_INET)
      return (ntohl(reinterpret_cast<const sockaddr_in*>(&addr)->sin_addr.s_addr) >> 24) == 127;
    if (addr.ss_family != AF_INET6)
      return false;
    const in6_addr& a = reinterpret_cast<const sockaddr_in6*>(&addr)->sin6_addr;
    return IN6_IS_ADDR_LOOPBACK(&a) ||
           (IN6_IS_ADDR_V4MAPPED(&a) && a.s6_addr[12] == 127);  // ::ffff:127.x.y.z
  }

  Transport m_socket;
  std::string m_host;
  std::uint16_t m_port = 0;
  bool m_loopback = false;
};

/// A pseudo-terminal for a rig emulator: the emulator talks on `master`, a driver opens `path`.
/// The emulator keeps the slave side open too, so that the master never sees a hang-up between
/// clients.
struct Pty {
  Transport master;
  Transport slave_keepalive;
  std::string path;
};

/// Opens a raw pseudo-terminal. Throws IoError.
inline Pty open_pty() {
  const int m = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (m < 0)
    detail::fail_errno("cannot open a pseudo-terminal");
  Pty pty;
  pty.master = Transport(m, "pty master");
  char name[128];
  if (::grantpt(m) < 0 || ::unlockpt(m) < 0 || ::ptsname_r(m, name, sizeof name) != 0)
    detail::fail_errno("cannot unlock the pseudo-terminal");
  pty.path = name;
  pty.slave_keepalive = open_serial(pty.path);
  return pty;
}

}  // namespace wpg
