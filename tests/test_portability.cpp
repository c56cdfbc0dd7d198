// <wpg/wpg.hpp> is portable: no wpg header reachable from it includes a POSIX or Linux header
// (<unistd.h>, <sys/socket.h>, <termios.h>, <netdb.h>, <fcntl.h>, ...), directly or through
// another wpg header; only the C++ standard library and Eigen. The one exception is the guarded
// fast path of detail/file_io.hpp, whose standard-C++ path test_files_portable builds and runs.
//
// The check walks wpg's own include tree as text (a macro check on a whole translation unit
// cannot work: with GCC 12 in C++20 mode, libstdc++'s <atomic>, which Eigen includes, brings in
// <unistd.h> itself).
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace {

namespace fs = std::filesystem;

fs::path include_dir() {
  const char* source = std::getenv("WPG_SOURCE_DIR");
  return fs::path(source != nullptr ? source : ".") / "include";
}

/// An include of one header: who includes what, and whether inside the POSIX block of
/// detail/file_io.hpp.
struct Include {
  std::string from, name;
  bool in_posix_block = false;
};

/// The header named by an `#include <...>` or `#include "..."` line, or "" for any other line.
std::string included(const std::string& line) {
  std::size_t at = line.find_first_not_of(" \t");
  if (at == std::string::npos || line[at] != '#')
    return "";
  at = line.find_first_not_of(" \t", at + 1);
  if (at == std::string::npos || line.compare(at, 7, "include") != 0)
    return "";
  at = line.find_first_not_of(" \t", at + 7);
  if (at == std::string::npos || (line[at] != '<' && line[at] != '"'))
    return "";
  const std::size_t end = line.find(line[at] == '<' ? '>' : '"', at + 1);
  return end == std::string::npos ? "" : line.substr(at + 1, end - at - 1);
}

std::vector<Include> includes_of(const std::string& header) {
  std::ifstream in(include_dir() / header);
  EXPECT_TRUE(in) << "cannot read " << header;
  std::vector<Include> out;
  bool posix_block = false;
  for (std::string line; std::getline(in, line);) {
    if (line.find("#define WPG_DETAIL_POSIX_FILES") != std::string::npos)
      posix_block = true;
    else if (posix_block && line.rfind("#endif", 0) == 0)
      posix_block = false;
    if (const std::string name = included(line); !name.empty())
      out.push_back({header, name, posix_block});
  }
  return out;
}

/// Every include reachable from `root`, wpg headers followed.
std::vector<Include> reachable(const std::string& root) {
  std::vector<Include> all;
  std::set<std::string> seen{root};
  std::vector<std::string> todo{root};
  while (!todo.empty()) {
    const std::string header = todo.back();
    todo.pop_back();
    for (const Include& inc : includes_of(header)) {
      all.push_back(inc);
      if (inc.name.rfind("wpg/", 0) == 0 && seen.insert(inc.name).second)
        todo.push_back(inc.name);
    }
  }
  return all;
}

/// The C++ standard library (no extension, no directory) and Eigen.
bool portable(const std::string& name) {
  return name.rfind("wpg/", 0) == 0 || name.rfind("Eigen/", 0) == 0 ||
         name.find_first_of("./") == std::string::npos;
}

TEST(Portability, TheUmbrellaReachesOnlyTheStandardLibraryAndEigen) {
  const std::vector<Include> all = reachable("wpg/wpg.hpp");
  ASSERT_GT(all.size(), 100u);  // the walk found the tree
  std::set<std::string> headers;
  for (const Include& inc : all) {
    headers.insert(inc.from);
    if (portable(inc.name))
      continue;
    EXPECT_TRUE(inc.from == "wpg/detail/file_io.hpp" && inc.in_posix_block)
        << inc.from << " includes <" << inc.name << ">";
  }
  // The driver wing is opt-in: nothing of it is reachable from the umbrella.
  for (const std::string& h : headers)
    EXPECT_NE(h.rfind("wpg/driver", 0), 0u) << h << " is reachable from <wpg/wpg.hpp>";
}

TEST(Portability, TheCheckSeesAPosixHeaderThroughAnotherWpgHeader) {
  // Its own truth: the driver wing includes POSIX headers, directly and through wpg headers.
  std::map<std::string, std::string> posix;  // header -> a POSIX include it reaches
  for (const Include& inc : reachable("wpg/driver.hpp"))
    if (!portable(inc.name))
      posix[inc.from] = inc.name;
  EXPECT_FALSE(posix.empty());
  EXPECT_TRUE(posix.count("wpg/driver/transport.hpp")) << "the transport includes POSIX headers";
}

}  // namespace
