// Progress of the long-running figure tools on a terminal: one line on stderr, rewritten in place,
// "label: done/total (p %), ETA s". Nothing at all when stderr is not a terminal (a log file, a
// pipe, CI), so what the tools write stays the same.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>
#include <unistd.h>
#include <utility>

class Progress {
 public:
  Progress(std::string label, std::uint64_t total)
      : m_label(std::move(label)),
        m_total(total),
        m_tty(::isatty(STDERR_FILENO) == 1),
        m_start(std::chrono::steady_clock::now()) {}
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  ~Progress() {
    if (m_tty && m_done > 0)
      std::fputc('\n', stderr);
  }

  /// Counts `n` more units of work done and redraws the line.
  void advance(std::uint64_t n = 1) {
    m_done += n;
    if (!m_tty)
      return;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - m_start).count();
    const double left = m_done < m_total ? elapsed / double(m_done) * double(m_total - m_done) : 0;
    std::fprintf(stderr, "\r%s: %llu/%llu (%.0f %%), ETA %.0f s   ", m_label.c_str(),
                 static_cast<unsigned long long>(m_done), static_cast<unsigned long long>(m_total),
                 100.0 * double(m_done) / double(m_total), left);
  }

 private:
  std::string m_label;
  std::uint64_t m_total;
  std::uint64_t m_done = 0;
  bool m_tty;
  std::chrono::steady_clock::time_point m_start;
};
