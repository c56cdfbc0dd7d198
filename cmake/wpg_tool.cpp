// The compiled side of <wpg_tool.hpp>: CLI11 is included here alone, so that it is compiled once
// for all of wpg's executables.
#include "wpg_tool.hpp"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <utility>

#include <CLI/CLI.hpp>

namespace wpg_tool {

std::string version_line(const std::string& tool) {
  return tool + " " + kVersion + " (" + commit() + ")";
}

Check::Check(std::function<std::string(std::string&)> check, std::string description)
    : m_validator(std::make_shared<CLI::Validator>(std::move(check), std::move(description))) {}

Check::Check(std::shared_ptr<const CLI::Validator> validator) : m_validator(std::move(validator)) {}

Check one_of(std::vector<std::string> members) {
  return Check(std::make_shared<CLI::IsMember>(std::move(members)));
}

Option* Option::check(const Check& check) {
  m_option->check(*check.m_validator);
  return this;
}

Option* Option::capture_default_str() {
  m_option->capture_default_str();
  return this;
}

Option* Option::default_str(const std::string& text) {
  m_option->default_str(text);
  return this;
}

Option* Option::delimiter(char separator) {
  m_option->delimiter(separator);
  return this;
}

Option* Option::expected(int count) {
  m_option->expected(count);
  return this;
}

std::size_t Option::count() const {
  return m_option->count();
}

App::App(const std::string& description) : m_app(std::make_unique<CLI::App>(description)) {}

App::~App() = default;

void App::describe(const std::string& tool, std::initializer_list<const char*> examples) {
  m_app->set_version_flag("--version", version_line(tool), "Print the version and exit");
  std::string footer = "Examples:\n";
  for (const char* example : examples)
    footer.append("  ").append(example).append("\n");
  m_app->footer(footer + "\n" + kExitCodes);
}

Option* App::keep(CLI::Option* option) {
  m_options.push_back(std::unique_ptr<Option>(new Option(option)));
  return m_options.back().get();
}

template <class T>
Option* App::add_option(const std::string& name, T& value, const std::string& help) {
  return keep(m_app->add_option(name, value, help));
}

template Option* App::add_option(const std::string&, bool&, const std::string&);
template Option* App::add_option(const std::string&, int&, const std::string&);
template Option* App::add_option(const std::string&, unsigned&, const std::string&);
template Option* App::add_option(const std::string&, std::uint64_t&, const std::string&);
template Option* App::add_option(const std::string&, double&, const std::string&);
template Option* App::add_option(const std::string&, std::string&, const std::string&);
template Option* App::add_option(const std::string&, std::vector<double>&, const std::string&);
template Option* App::add_option(const std::string&, std::vector<std::uint64_t>&,
                                 const std::string&);
template Option* App::add_option(const std::string&, std::vector<std::string>&, const std::string&);

Option* App::add_flag(const std::string& name, bool& value, const std::string& help) {
  return keep(m_app->add_flag(name, value, help));
}

void App::parse(int argc, char** argv) {
  try {
    m_app->parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // What CLI11 prints for it (help and version on stdout, the error on stderr); 0 for --help
    // and --version, 2 for anything else.
    throw Exit{m_app->exit(e) == 0 ? 0 : 2};
  }
}

Check real(const std::string& description, const std::string& expected,
           std::function<bool(double)> ok) {
  return Check(
      [expected, ok = std::move(ok)](std::string& text) -> std::string {
        char* end = nullptr;
        const double value = text.empty() || std::isspace(static_cast<unsigned char>(text[0]))
                                 ? std::nan("")
                                 : std::strtod(text.c_str(), &end);
        const bool read = end == text.c_str() + text.size() && std::isfinite(value);
        return read && ok(value) ? std::string() : "expected " + expected + ", got '" + text + "'";
      },
      description);
}

Check positive() {
  return real("POSITIVE", "a finite number > 0", [](double v) { return v > 0.0; });
}

Check non_negative() {
  return real("NONNEGATIVE", "a finite number >= 0", [](double v) { return v >= 0.0; });
}

Check probability() {
  return real("PROBABILITY", "a probability in [0, 1]",
              [](double v) { return v >= 0.0 && v <= 1.0; });
}

Check finite() {
  return real("FINITE", "a finite number", [](double) { return true; });
}

Check path() {
  return Check(
      [](std::string& text) -> std::string {
        return text.empty() ? "expected a path, got an empty string" : std::string();
      },
      "PATH");
}

}  // namespace wpg_tool
