#include "dem/data_file.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <numbers>
#include <numeric>
#include <sstream>
#include <string_view>
#include <unordered_map>

namespace drumseg::dem {

namespace {

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return std::string(s.substr(b, e - b + 1));
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

class Parser {
public:
  explicit Parser(std::string path) : path_(std::move(path)) {}
  [[noreturn]] void fail(int line, const std::string& why) const {
    throw DataFileError(path_ + ":" + std::to_string(line) + ": " + why);
  }
  double number(const std::string& w, int line, const char* what) const {
    double v = 0;
    const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
    if (ec != std::errc() || end != w.data() + w.size() || !std::isfinite(v))
      fail(line, std::string(what) + ": not a finite number (got \"" + w + "\")");
    return v;
  }
  std::int64_t integer(const std::string& w, int line, const char* what) const {
    std::int64_t v = 0;
    const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
    if (ec != std::errc() || end != w.data() + w.size()) fail(line, std::string(what) + ": not an integer (got \"" + w + "\")");
    return v;
  }

private:
  std::string path_;
};

// Sections other codes write that hold nothing drumseg needs (the granular styles have no masses).
bool skipped_section(const std::string& name) {
  return name == "Masses" || (name.size() > 7 && name.compare(name.size() - 7, 7, " Coeffs") == 0);
}

}  // namespace

void write_data_file(const std::string& path, const Particles& p, const Scene& scene, int atom_types,
                     const std::string& title) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "w"), std::fclose);
  if (!f) throw DataFileError(path + ": cannot write");
  std::vector<std::size_t> order(p.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p.id[a] < p.id[b]; });
  const double r = scene.drum.radius, l = scene.drum.length;
  std::FILE* out = f.get();
  std::fprintf(out, "%s\n\n%zu atoms\n%d atom types\n\n", title.c_str(), p.size(), atom_types);
  std::fprintf(out, "%.17g %.17g xlo xhi\n%.17g %.17g ylo yhi\n%.17g %.17g zlo zhi\n\nAtoms # sphere\n\n", -r, r, -r, r,
               0.0, l);
  const double density = scene.grains.density;
  // A periodic drum's grains move past its ends between list builds; the box holds them wrapped
  // (a z that rounds to l is the same point as 0). A z that is not finite is written as it is, so
  // that reading the file refuses it.
  const auto box_z = [&](double z) {
    if (scene.drum.axis != Axis::periodic || !std::isfinite(z)) return z;
    const double w = z - l * std::floor(z / l);
    return w < l ? w : 0.0;
  };
  for (std::size_t i : order)
    std::fprintf(out, "%lld %d %.17g %.17g %.17g %.17g %.17g\n", static_cast<long long>(p.id[i] + 1),
                 p.species[i] == small ? 1 : 2, 2 * p.radius[i], density, p.x[i], p.y[i], box_z(p.z[i]));
  std::fprintf(out, "\nVelocities\n\n");
  for (std::size_t i : order)
    std::fprintf(out, "%lld %.17g %.17g %.17g %.17g %.17g %.17g\n", static_cast<long long>(p.id[i] + 1), p.vx[i],
                 p.vy[i], p.vz[i], p.wx[i], p.wy[i], p.wz[i]);
  if (std::fflush(out) != 0 || std::ferror(out)) throw DataFileError(path + ": write failed");
}

DataFile read_data_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw DataFileError(path + ": cannot read data file");
  const Parser P(path);
  DataFile d;
  std::vector<std::string> lines;
  for (std::string s; std::getline(in, s);) lines.push_back(s);
  if (lines.empty()) throw DataFileError(path + ": empty data file");
  d.title = trim(lines[0]);

  std::int64_t atoms = -1;
  bool box_seen[3] = {false, false, false};
  std::size_t k = 1;
  const auto content = [&](std::size_t i) { return trim(std::string_view(lines[i]).substr(0, lines[i].find('#'))); };
  // Header: counts and box, up to the first section keyword (a line that starts with a letter).
  for (; k < lines.size(); ++k) {
    const std::string c = content(k);
    if (c.empty()) continue;
    if (std::isalpha(static_cast<unsigned char>(c[0]))) break;
    const auto w = split(c);
    const int line = static_cast<int>(k + 1);
    if (w.size() == 2 && w[1] == "atoms") {
      atoms = P.integer(w[0], line, "atoms");
      if (atoms < 0) P.fail(line, "atoms: must be >= 0");
    } else if (w.size() == 3 && w[1] == "atom" && w[2] == "types") {
      const std::int64_t t = P.integer(w[0], line, "atom types");
      if (t < 2 || t > 1000) P.fail(line, "atom types: must be >= 2 (1 = small, 2 = large) and <= 1000");
      d.atom_types = static_cast<int>(t);
    } else if (w.size() == 4 && w[2].size() == 3 && w[2][0] >= 'x' && w[2][0] <= 'z' &&
               w[2] == std::string(1, w[2][0]) + "lo" && w[3] == std::string(1, w[2][0]) + "hi") {
      const int axis = w[2][0] - 'x';
      d.box[axis][0] = P.number(w[0], line, "box");
      d.box[axis][1] = P.number(w[1], line, "box");
      box_seen[axis] = true;
    } else if (w.size() == 6 && w[3] == "xy") {
      P.fail(line, "a triclinic box is not supported");
    } else if (w.size() >= 2 && P.integer(w[0], line, "header count") == 0) {
      continue;  // "0 bonds" and the like: nothing of it exists
    } else {
      P.fail(line, "unsupported header line \"" + c + "\"");
    }
  }
  if (atoms < 0) throw DataFileError(path + ": no \"N atoms\" header line");
  for (int a = 0; a < 3; ++a)
    if (!box_seen[a]) throw DataFileError(path + ": no " + std::string(1, char('x' + a)) + "lo " + char('x' + a) + "hi header line");

  std::unordered_map<std::int64_t, std::size_t> index;
  bool atoms_seen = false;
  std::vector<char> has_velocity;
  while (k < lines.size()) {
    const std::string name = content(k);
    const int name_line = static_cast<int>(k + 1);
    ++k;
    // The section's entries: every line up to the next keyword.
    std::vector<std::size_t> entries;
    for (; k < lines.size(); ++k) {
      const std::string c = content(k);
      if (c.empty()) continue;
      if (std::isalpha(static_cast<unsigned char>(c[0]))) break;
      entries.push_back(k);
    }
    if (skipped_section(name)) continue;
    if (name == "Atoms") {
      if (atoms_seen) P.fail(name_line, "a second Atoms section");
      atoms_seen = true;
      for (std::size_t e : entries) {
        const int line = static_cast<int>(e + 1);
        const auto w = split(content(e));
        if (w.size() != 7 && w.size() != 10)
          P.fail(line, "Atoms: expected id type diameter density x y z [ix iy iz] (atom_style sphere), got " +
                           std::to_string(w.size()) + " columns");
        DataGrain g;
        g.line = line;
        g.id = P.integer(w[0], line, "atom id");
        if (g.id < 1) P.fail(line, "atom id: must be >= 1 (got " + w[0] + ")");
        const std::int64_t t = P.integer(w[1], line, "atom type");
        if (t < 1 || t > d.atom_types)
          P.fail(line, "atom type " + w[1] + " outside 1.." + std::to_string(d.atom_types));
        g.type = static_cast<int>(t);
        g.diameter = P.number(w[2], line, "diameter");
        g.density = P.number(w[3], line, "density");
        g.x = P.number(w[4], line, "x");
        g.y = P.number(w[5], line, "y");
        g.z = P.number(w[6], line, "z");
        if (w.size() == 10)
          for (int f = 7; f < 10; ++f)
            if (P.integer(w[f], line, "image flag") != 0) P.fail(line, "a non-zero image flag (a grain outside the drum)");
        if (!index.emplace(g.id, d.grains.size()).second) P.fail(line, "atom id " + w[0] + " appears twice");
        d.grains.push_back(g);
      }
      if (static_cast<std::int64_t>(d.grains.size()) != atoms)
        P.fail(name_line, "Atoms: " + std::to_string(d.grains.size()) + " entries, the header says " +
                              std::to_string(atoms) + " atoms");
      has_velocity.assign(d.grains.size(), 0);
    } else if (name == "Velocities") {
      if (!atoms_seen) P.fail(name_line, "Velocities before Atoms");
      if (d.has_velocities) P.fail(name_line, "a second Velocities section");
      d.has_velocities = true;
      for (std::size_t e : entries) {
        const int line = static_cast<int>(e + 1);
        const auto w = split(content(e));
        if (w.size() != 7) P.fail(line, "Velocities: expected id vx vy vz wx wy wz, got " + std::to_string(w.size()) + " columns");
        const std::int64_t id = P.integer(w[0], line, "atom id");
        const auto it = index.find(id);
        if (it == index.end()) P.fail(line, "Velocities: atom id " + w[0] + " is not in Atoms");
        if (has_velocity[it->second]) P.fail(line, "Velocities: atom id " + w[0] + " appears twice");
        has_velocity[it->second] = 1;
        DataGrain& g = d.grains[it->second];
        g.vx = P.number(w[1], line, "vx");
        g.vy = P.number(w[2], line, "vy");
        g.vz = P.number(w[3], line, "vz");
        g.wx = P.number(w[4], line, "wx");
        g.wy = P.number(w[5], line, "wy");
        g.wz = P.number(w[6], line, "wz");
      }
      if (entries.size() != d.grains.size())
        P.fail(name_line, "Velocities: " + std::to_string(entries.size()) + " entries for " +
                              std::to_string(d.grains.size()) + " atoms");
    } else {
      P.fail(name_line, "unsupported section \"" + name + "\"");
    }
  }
  if (!atoms_seen && atoms > 0) throw DataFileError(path + ": no Atoms section");
  return d;
}

void load_data_grains(Engine& engine, const DataFile& file, const std::string& path, const Scene& scene) {
  const Parser P(path);
  const SpeciesProperties& sp = engine.config().species;
  const double rd = scene.drum.radius, l = scene.drum.length;
  const bool periodic = scene.drum.axis == Axis::periodic;
  const auto close = [](double a, double b) { return std::abs(a - b) <= 1e-6 * std::abs(b); };
  for (const DataGrain& g : file.grains) {
    if (g.type > 2) P.fail(g.line, "atom type " + std::to_string(g.type) + ": only 1 (small) and 2 (large) hold grains");
    const Species s = g.type == 1 ? small : large;
    const double r = sp.radius[s];
    std::ostringstream at;
    at.precision(6);
    if (!close(g.diameter, 2 * r)) {
      at << "diameter " << g.diameter << " of type " << g.type << " is not 2 x grains." << (s == small ? "small" : "large")
         << "_radius = " << 2 * r;
      P.fail(g.line, at.str());
    }
    if (!close(g.density, scene.grains.density)) {
      at << "density " << g.density << " is not grains.density = " << scene.grains.density;
      P.fail(g.line, at.str());
    }
    const double rho = std::hypot(g.x, g.y);
    const double limit = scene.time.max_overlap * r;
    const bool inside_cylinder = rho < rd && rho + r - rd <= limit;
    const bool inside_axis = periodic ? (g.z >= 0 && g.z < l) : (g.z > 0 && g.z < l && r - g.z <= limit && g.z + r - l <= limit);
    if (!inside_cylinder || !inside_axis) {
      at << "grain " << g.id << " at (" << g.x << ", " << g.y << ", " << g.z << ") is outside the drum (radius " << rd
         << ", length " << l << ", walls overlapped by at most time.max_overlap = " << scene.time.max_overlap
         << " of a radius)";
      P.fail(g.line, at.str());
    }
  }
  Particles& p = engine.particles();
  if (p.size() != 0) throw DataFileError(path + ": the engine already holds grains");
  for (const DataGrain& g : file.grains) {
    engine.add(g.type == 1 ? small : large, g.x, g.y, g.z, g.id - 1);
    const std::size_t i = p.size() - 1;
    p.vx[i] = g.vx;
    p.vy[i] = g.vy;
    p.vz[i] = g.vz;
    p.wx[i] = g.wx;
    p.wy[i] = g.wy;
    p.wz[i] = g.wz;
  }
}

}  // namespace drumseg::dem
