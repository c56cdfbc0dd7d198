// What every text-loader fuzz target shares (fuzz_generator.cpp, fuzz_optimizer.cpp,
// fuzz_mock_plate.cpp, fuzz_learner_state.cpp, fuzz_trial_log.cpp): the property checked on
// every input, and the seed corpus written from real saved states at start-up.
//
// The property, besides the sanitizers': a loader either
// - accepts the text, and then what it saves loads again and saves to the same text (load, save,
//   load, save is a fixed point), or
// - refuses it with wpg::FormatError, leaving the object as it was (it saves what it saved
//   before). Any other exception escapes to libFuzzer, which reports it as a finding.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <wpg/core/error.hpp>

namespace fuzz_loader {

/// Prints what went wrong and aborts, so that libFuzzer saves the input.
[[noreturn]] inline void fail(const char* what, const std::string& first,
                              const std::string& second) {
  std::fprintf(stderr, "fuzz: %s\n--- first:\n%s\n--- second:\n%s\n", what, first.c_str(),
               second.c_str());
  std::abort();
}

/// Checks the property on `text` for an object of which `load(object, std::istream&)` and
/// `save(const object&) -> std::string` are the loader and the saver. `object` is loaded in
/// place; it is whatever the previous input left, so inputs test loading over any state.
template <class Object, class Load, class Save>
void check_round_trip(Object& object, std::string_view text, Load load, Save save) {
  const std::string before = save(object);
  try {
    std::istringstream in{std::string(text)};
    load(object, in);
  } catch (const wpg::FormatError&) {
    if (save(object) != before)
      fail("a refused text changed the object", before, save(object));
    return;
  }
  const std::string first = save(object);
  try {
    std::istringstream in(first);
    load(object, in);
  } catch (const wpg::FormatError& e) {
    fail(e.what(), first, "(refused on reload)");
  }
  if (const std::string second = save(object); second != first)
    fail("load -> save is not a fixed point", first, second);
}

/// Writes `seeds` as files seed-0, seed-1, ... into every directory named on the command line
/// (libFuzzer's corpus directories) that is still empty, so that a run starts from real states.
inline void write_seeds(int argc, char** argv, const std::vector<std::string>& seeds) {
  for (int i = 1; i < argc; ++i) {
    const std::filesystem::path dir = argv[i];
    std::error_code error;
    if (argv[i][0] == '-' || !std::filesystem::is_directory(dir, error) ||
        !std::filesystem::is_empty(dir, error))
      continue;
    for (std::size_t k = 0; k < seeds.size(); ++k)
      std::ofstream(dir / ("seed-" + std::to_string(k)), std::ios::binary) << seeds[k];
  }
}

}  // namespace fuzz_loader
