// A campaign's run names: a file NAME_sSEED.h5 is seed SEED of the group NAME (scripts/reproduce.sh
// names them so); any other file is a group of its own.
#pragma once

#include <filesystem>
#include <string>

namespace drumseg::apps {

struct RunName {
  std::string name, group, seed;  // seed: "" when the name carries none
};

inline RunName run_name(const std::string& path) {
  RunName r;
  r.name = std::filesystem::path(path).stem().string();
  const auto cut = r.name.rfind("_s");
  const bool seeded = cut != std::string::npos && cut + 2 < r.name.size() &&
                      r.name.find_first_not_of("0123456789", cut + 2) == std::string::npos;
  r.group = seeded ? r.name.substr(0, cut) : r.name;
  r.seed = seeded ? r.name.substr(cut + 2) : "";
  return r;
}

}  // namespace drumseg::apps
