#include "apps/commands.hpp"

#include "dem/run.hpp"
#include "fields/h5.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <string>

namespace drumseg::apps {

namespace {

namespace h5 = fields::h5;

struct CompactOptions {
  std::string run, output;
  double every = 0;             // rotations between kept snapshots; 0: every one
  std::string positions = "z";  // which coordinates a kept snapshot holds
  bool snapshots = true;
};

// A snapshot reduced to what tracks grains along the axis: id, species, label and the chosen
// coordinates in single precision (about 20 um at a metre, a hundredth of a small grain), in id
// order so that the ids and species compress to almost nothing.
void write_reduced(h5::File& out, const h5::File& in, const std::string& g, const std::string& positions) {
  const auto id = in.read<std::int64_t>(g + "/id");
  std::vector<std::size_t> order(id.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return id[a] < id[b]; });
  const auto permuted = [&](auto values) {
    decltype(values) v(values.size());
    if (values.size() != order.size()) throw dem::RunError(in.path() + ": arrays of " + g + " differ in length", dem::exit_bad_input);
    for (std::size_t k = 0; k < order.size(); ++k) v[k] = values[order[k]];
    return v;
  };
  out.write_packed(g + "/id", permuted(id));
  out.write_packed(g + "/species", permuted(in.read<std::uint8_t>(g + "/species")));
  out.write_packed(g + "/label", permuted(in.read<std::int32_t>(g + "/label")));
  for (const char axis : positions) {
    const std::string name(1, axis);
    const auto d = permuted(in.read<double>(g + "/" + name));
    out.write_packed(g + "/" + name, std::vector<float>(d.begin(), d.end()));
  }
  for (const char* a : {"time", "rotations"}) out.set_attr(g, a, in.attr_double(g, a));
}

void compact(const CompactOptions& o) {
  if (o.positions.empty() || o.positions.find_first_not_of("xyz") != std::string::npos)
    throw dem::RunError("--positions: " + o.positions + " is not a subset of xyz", dem::exit_bad_input);
  if (!std::filesystem::exists(o.run)) throw dem::RunError(o.run + ": no such run file", dem::exit_bad_input);
  const h5::File in = h5::File::open(o.run, h5::File::Mode::read_only);
  for (const char* g : {"/scene", "/fields", "/series"})
    if (!in.exists(g)) throw dem::RunError(o.run + ": not a run file (no " + std::string(g) + ")", dem::exit_bad_input);
  const std::string tmp = o.output + ".tmp";
  int kept = 0;
  {
    h5::File out = h5::File::create(tmp);
    for (const char* g : {"/scene", "/fields", "/series", "/spectra"})
      if (in.exists(g)) out.copy_from(in, g);
    double last = -1e300;
    if (o.snapshots && in.exists("/snapshots"))
      for (const std::string& name : in.children("/snapshots")) {
        const std::string g = "/snapshots/" + name;
        const double rot = in.attr_double(g, "rotations");
        if (rot < last + o.every - 1e-9) continue;
        write_reduced(out, in, g, o.positions);
        last = rot;
        ++kept;
      }
    out.set_attr("/scene", "compact", std::string("snapshots reduced to id, species, label and " + o.positions +
                                                  " (single precision) by drumseg compact"));
    out.close();
  }
  std::filesystem::rename(tmp, o.output);
  std::printf("drumseg compact: %s -> %s: fields, series and %d snapshots (%s), %.3g MB\n", o.run.c_str(),
              o.output.c_str(), kept, o.positions.c_str(),
              static_cast<double>(std::filesystem::file_size(o.output)) / 1e6);
}

void add_compact(CLI::App& app) {
  auto opt = std::make_shared<CompactOptions>();
  CLI::App* cmd = app.add_subcommand(
      "compact",
      "Write a compact copy of a run file: scene, fields and series whole, snapshots reduced to id, species, label "
      "and chosen coordinates in single precision (compress it further with h5repack -f SHUF -f GZIP=6)");
  cmd->add_option("run", opt->run, "Run file (HDF5)")->required();
  cmd->add_option("output", opt->output, "Compact run file to write (replaced if it exists)")->required();
  cmd->add_option("--snapshot-every", opt->every, "Keep a snapshot at most every this many rotations (0: all)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--positions", opt->positions, "Coordinates kept per grain: z, xz, xyz ... (default z)");
  cmd->add_flag("!--no-snapshots", opt->snapshots, "Keep no snapshots");
  cmd->callback([opt]() { guarded("compact", [&] { compact(*opt); }); });
}

const CommandRegistration registration{16, add_compact};

}  // namespace

}  // namespace drumseg::apps
