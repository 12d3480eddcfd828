#include "dem/scene.hpp"

#include <algorithm>
#include <charconv>
#include <climits>
#include <cstdio>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>
#include <numbers>
#include <sstream>
#include <string_view>
#include <variant>

#include <toml++/toml.h>

namespace drumseg::dem {

namespace {

// One scene key: where it lives in the TOML and in the struct. The list below is the single
// source of the key names, their order in to_toml and the set of accepted keys.
using Ref = std::variant<double*, bool*, std::int64_t*, std::uint64_t*, int*, Scaling*,
                         Tangential*, Axis*, std::string*>;
struct Field {
  std::string_view section;  // empty for top-level keys
  std::string_view key;
  Ref (*ref)(Scene&);
  // Keys of the spring law alone: absent from a scene's text and attributes under the other laws,
  // whose run files are as before the law existed.
  bool spring_only = false;
};

#define DRUMSEG_FIELD(sec, member) \
  Field{#sec, #member, [](Scene& s) -> Ref { return &s.sec.member; }}

const Field kFields[] = {
    Field{"", "seed", [](Scene& s) -> Ref { return &s.seed; }},
    DRUMSEG_FIELD(drum, radius),
    DRUMSEG_FIELD(drum, length),
    DRUMSEG_FIELD(drum, rotation_rate),
    DRUMSEG_FIELD(drum, fill_fraction),
    DRUMSEG_FIELD(drum, axis),
    DRUMSEG_FIELD(drum, caps_rotate),
    DRUMSEG_FIELD(drum, gravity),
    DRUMSEG_FIELD(grains, small_radius),
    DRUMSEG_FIELD(grains, large_radius),
    DRUMSEG_FIELD(grains, density),
    DRUMSEG_FIELD(grains, volume_ratio),
    DRUMSEG_FIELD(grains, n_small),
    DRUMSEG_FIELD(grains, n_large),
    DRUMSEG_FIELD(contact, scaling),
    DRUMSEG_FIELD(contact, k0),
    DRUMSEG_FIELD(contact, gamma0),
    DRUMSEG_FIELD(contact, r0),
    DRUMSEG_FIELD(contact, gamma_t),
    DRUMSEG_FIELD(contact, restitution),
    DRUMSEG_FIELD(contact, tangential),
    Field{"contact", "spring_stiffness_ratio", [](Scene& s) -> Ref { return &s.contact.spring_stiffness_ratio; }, true},
    Field{"contact", "spring_damping_ratio", [](Scene& s) -> Ref { return &s.contact.spring_damping_ratio; }, true},
    DRUMSEG_FIELD(friction, SS),
    DRUMSEG_FIELD(friction, LL),
    DRUMSEG_FIELD(friction, SL),
    DRUMSEG_FIELD(friction, SW),
    DRUMSEG_FIELD(friction, LW),
    DRUMSEG_FIELD(friction, S_cap),
    DRUMSEG_FIELD(friction, L_cap),
    DRUMSEG_FIELD(time, dt_fraction),
    DRUMSEG_FIELD(time, rotations),
    DRUMSEG_FIELD(time, allow_unstable),
    DRUMSEG_FIELD(time, max_overlap),
    DRUMSEG_FIELD(fill, insert_solid_fraction),
    DRUMSEG_FIELD(fill, settle_energy),
    DRUMSEG_FIELD(fill, max_settle_time),
    DRUMSEG_FIELD(neighbour, skin),
    DRUMSEG_FIELD(output, slices),
    DRUMSEG_FIELD(output, sample_interval),
    DRUMSEG_FIELD(output, snapshot_interval),
    DRUMSEG_FIELD(output, checkpoint_interval),
    DRUMSEG_FIELD(output, core_fraction),
    DRUMSEG_FIELD(output, label_time),
    DRUMSEG_FIELD(output, label_bins),
    DRUMSEG_FIELD(initial, from),
    DRUMSEG_FIELD(initial, settle),
};

#undef DRUMSEG_FIELD

constexpr std::string_view kSections[] = {"drum", "grains", "contact",   "friction",
                                          "time", "fill",   "neighbour", "output",
                                          "initial"};

std::string path_of(const Field& f) {
  return f.section.empty() ? std::string(f.key) : std::string(f.section) + "." + std::string(f.key);
}

// The keys a scene shows (to_toml, scene_keys): the spring law's only under it.
std::vector<const Field*> shown_fields(const Scene& scene) {
  std::vector<const Field*> out;
  for (const Field& f : kFields)
    if (!f.spring_only || scene.contact.tangential == Tangential::spring) out.push_back(&f);
  return out;
}

const Field* find_field(std::string_view section, std::string_view key) {
  for (const Field& f : kFields)
    if (f.section == section && f.key == key) return &f;
  return nullptr;
}

bool is_section(std::string_view name) {
  return std::find(std::begin(kSections), std::end(kSections), name) != std::end(kSections);
}

// Shortest text that reads back to the same double; always a TOML float (never an integer).
std::string format_double(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, end);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

// A TOML basic string: quotes, backslashes and control characters escaped.
std::string toml_string(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string percent(double fraction) {
  std::ostringstream out;
  out << std::setprecision(3) << 100 * fraction;
  return out.str();
}

template <class E>
struct EnumNames;
template <>
struct EnumNames<Scaling> {
  static constexpr Scaling values[] = {Scaling::as_printed, Scaling::consistent,
                                       Scaling::exact_restitution};
};
template <>
struct EnumNames<Tangential> {
  static constexpr Tangential values[] = {Tangential::implicit, Tangential::explicit_, Tangential::spring};
};
template <>
struct EnumNames<Axis> {
  static constexpr Axis values[] = {Axis::caps, Axis::periodic};
};

std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return "table";
    case toml::node_type::array: return "array";
    case toml::node_type::string: return "string";
    case toml::node_type::integer: return "integer";
    case toml::node_type::floating_point: return "float";
    case toml::node_type::boolean: return "boolean";
    default: return "date/time";
  }
}

// Error messages must stay on one line whatever the input held.
std::string one_line(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  std::replace(s.begin(), s.end(), '\r', ' ');
  return s;
}

// Builds "<origin>: <path>: <reason>", where origin is the `--set` that supplied the key, if
// any, else the file.
class Reporter {
public:
  explicit Reporter(std::string origin) : origin_(std::move(origin)) {}
  void mark_override(const std::string& path) { overridden_[path] = "--set " + path; }

  [[noreturn]] void fail(const std::string& path, const std::string& reason) const {
    auto it = overridden_.find(path);
    const std::string& origin = it == overridden_.end() ? origin_ : it->second;
    throw SceneError(one_line(origin + ": " + path + ": " + reason));
  }

private:
  std::string origin_;
  std::map<std::string, std::string> overridden_;
};

template <class E>
void read_enum(const toml::node& n, E* out, const std::string& path, const Reporter& rep) {
  std::string allowed;
  for (E e : EnumNames<E>::values) allowed += (allowed.empty() ? "" : ", ") + std::string(name(e));
  if (!n.is_string()) rep.fail(path, "expected a string, one of " + allowed + " (got " + type_name(n) + ")");
  auto s = n.value<std::string>();
  for (E e : EnumNames<E>::values)
    if (*s == name(e)) {
      *out = e;
      return;
    }
  rep.fail(path, "must be one of " + allowed + " (got \"" + *s + "\")");
}

void read_value(const toml::node& n, Ref ref, const std::string& path, const Reporter& rep) {
  std::visit(
      [&](auto* p) {
        using T = std::remove_pointer_t<decltype(p)>;
        if constexpr (std::is_same_v<T, double>) {
          if (!n.is_number()) rep.fail(path, "expected a number (got " + type_name(n) + ")");
          double v = *n.value<double>();
          if (!std::isfinite(v)) rep.fail(path, "must be finite (got " + format_double(v) + ")");
          *p = v;
        } else if constexpr (std::is_same_v<T, bool>) {
          if (!n.is_boolean()) rep.fail(path, "expected a boolean (got " + type_name(n) + ")");
          *p = *n.value<bool>();
        } else if constexpr (std::is_same_v<T, std::string>) {
          if (!n.is_string()) rep.fail(path, "expected a string (got " + type_name(n) + ")");
          *p = *n.value<std::string>();
        } else if constexpr (std::is_integral_v<T>) {
          if (!n.is_integer()) rep.fail(path, "expected an integer (got " + type_name(n) + ")");
          std::int64_t v = *n.value<std::int64_t>();
          if constexpr (std::is_same_v<T, std::uint64_t>) {
            if (v < 0) rep.fail(path, "must be >= 0 (got " + std::to_string(v) + ")");
          } else if constexpr (std::is_same_v<T, int>) {
            if (v < INT_MIN || v > INT_MAX)
              rep.fail(path, "out of range for an integer (got " + std::to_string(v) + ")");
          }
          *p = static_cast<T>(v);
        } else {
          read_enum(n, p, path, rep);
        }
      },
      ref);
}

std::string literal(Ref ref) {
  return std::visit(
      [](auto* p) -> std::string {
        using T = std::remove_pointer_t<decltype(p)>;
        if constexpr (std::is_same_v<T, double>) return format_double(*p);
        else if constexpr (std::is_same_v<T, bool>) return *p ? "true" : "false";
        else if constexpr (std::is_integral_v<T>) return std::to_string(*p);
        else if constexpr (std::is_same_v<T, std::string>) return toml_string(*p);
        else return "\"" + std::string(name(*p)) + "\"";
      },
      ref);
}

// A `--set` value is a TOML value when it parses as one; otherwise the bare text is a string,
// so that `drum.axis=periodic` needs no shell-quoted quotes.
toml::table parse_override_value(const std::string& text) {
  try {
    toml::table t = toml::parse("v = " + text);
    if (t.size() == 1 && t.contains("v")) return t;
  } catch (const toml::parse_error&) {
  }
  toml::table t;
  t.insert("v", text);
  return t;
}

std::string trim(std::string_view s) {
  auto b = s.find_first_not_of(" \t");
  if (b == std::string_view::npos) return {};
  auto e = s.find_last_not_of(" \t");
  return std::string(s.substr(b, e - b + 1));
}

void apply_override(toml::table& root, const std::string& text, const std::string& file_origin,
                    Reporter& rep) {
  auto eq = text.find('=');
  std::string path = eq == std::string::npos ? std::string() : trim(text.substr(0, eq));
  if (path.empty())
    throw SceneError(one_line("--set \"" + text + "\": malformed override, expected section.key=value"));
  auto dot = path.find('.');
  std::string section = dot == std::string::npos ? std::string() : path.substr(0, dot);
  std::string key = dot == std::string::npos ? path : path.substr(dot + 1);
  if (key.empty() || key.find('.') != std::string::npos || (dot != std::string::npos && section.empty()))
    throw SceneError(one_line("--set " + path + ": " + path +
                              ": malformed key path, expected section.key or a top-level key"));

  toml::table value = parse_override_value(trim(text.substr(eq + 1)));
  rep.mark_override(path);
  toml::table* target = &root;
  if (!section.empty()) {
    if (toml::node* existing = root.get(section)) {
      if (!existing->is_table())
        throw SceneError(one_line(file_origin + ": " + section + ": expected a section ([" + section +
                                  "]) (got " + type_name(*existing) + ")"));
    } else {
      rep.mark_override(section);
      root.insert(section, toml::table{});
    }
    target = root.get(section)->as_table();
  }
  target->insert_or_assign(key, std::move(*value.get("v")));
}

[[noreturn]] void fail_range(const Reporter& rep, const std::string& path, const std::string& rule,
                             double got) {
  rep.fail(path, "must be " + rule + " (got " + format_double(got) + ")");
}

void require(bool ok, const Reporter& rep, const std::string& path, const std::string& rule,
             double got) {
  if (!ok) fail_range(rep, path, rule, got);
}

void validate(const Scene& s, const Reporter& rep) {
  const auto& d = s.drum;
  const auto& g = s.grains;
  const auto& c = s.contact;
  const auto& f = s.friction;
  const auto& o = s.output;

  require(d.radius > 0, rep, "drum.radius", "> 0", d.radius);
  require(d.length > 0, rep, "drum.length", "> 0", d.length);
  require(d.fill_fraction > 0 && d.fill_fraction < 0.5, rep, "drum.fill_fraction",
          "> 0 and < 0.5 (the drum is less than half filled)", d.fill_fraction);
  require(d.gravity >= 0, rep, "drum.gravity", ">= 0", d.gravity);

  require(g.small_radius > 0, rep, "grains.small_radius", "> 0", g.small_radius);
  require(g.large_radius > 0, rep, "grains.large_radius", "> 0", g.large_radius);
  require(g.large_radius >= g.small_radius, rep, "grains.large_radius",
          ">= grains.small_radius = " + format_double(g.small_radius), g.large_radius);
  require(d.radius > 2 * g.large_radius, rep, "drum.radius",
          "> 2 x grains.large_radius = " + format_double(2 * g.large_radius), d.radius);
  require(g.density > 0, rep, "grains.density", "> 0", g.density);
  require(g.volume_ratio > 0, rep, "grains.volume_ratio", "> 0", g.volume_ratio);
  if (g.n_small < 0) rep.fail("grains.n_small", "must be >= 0 (got " + std::to_string(g.n_small) + ")");
  if (g.n_large < 0) rep.fail("grains.n_large", "must be >= 0 (got " + std::to_string(g.n_large) + ")");
  if ((g.n_small > 0) != (g.n_large > 0))
    rep.fail(g.n_small > 0 ? "grains.n_large" : "grains.n_small",
             "give both grains.n_small and grains.n_large (> 0), or neither (got n_small = " +
                 std::to_string(g.n_small) + ", n_large = " + std::to_string(g.n_large) + ")");
  if (g.n_small > 0) {
    // A poured bed is at most ~0.6 solid, and the drum is always less than half full (the paper).
    constexpr double kBedSolidFraction = 0.6;
    const double sphere = 4.0 / 3.0 * std::numbers::pi;
    double solid = sphere * (static_cast<double>(g.n_small) * std::pow(g.small_radius, 3) +
                             static_cast<double>(g.n_large) * std::pow(g.large_radius, 3));
    double drum = std::numbers::pi * d.radius * d.radius * d.length;
    double fill = solid / kBedSolidFraction / drum;
    if (fill >= 0.5)
      rep.fail("grains.n_small", "too many grains for the drum: the bed (solid / 0.6) would fill " +
                                     percent(fill) + " % of it, must be < 50 %");
  }

  require(c.k0 > 0, rep, "contact.k0", "> 0", c.k0);
  require(c.gamma0 >= 0, rep, "contact.gamma0", ">= 0", c.gamma0);
  require(c.r0 > 0, rep, "contact.r0", "> 0", c.r0);
  require(c.gamma_t >= 0, rep, "contact.gamma_t", ">= 0", c.gamma_t);
  require(c.restitution > 0 && c.restitution <= 1, rep, "contact.restitution", "> 0 and <= 1",
          c.restitution);
  require(c.spring_stiffness_ratio > 0 && c.spring_stiffness_ratio <= 10, rep, "contact.spring_stiffness_ratio",
          "> 0 and <= 10", c.spring_stiffness_ratio);
  require(c.spring_damping_ratio >= 0 && c.spring_damping_ratio <= 10, rep, "contact.spring_damping_ratio",
          ">= 0 and <= 10", c.spring_damping_ratio);
  const ContactSpec defaults;
  if (c.tangential != Tangential::spring) {
    if (c.spring_stiffness_ratio != defaults.spring_stiffness_ratio)
      rep.fail("contact.spring_stiffness_ratio", "applies only with contact.tangential = \"spring\"");
    if (c.spring_damping_ratio != defaults.spring_damping_ratio)
      rep.fail("contact.spring_damping_ratio", "applies only with contact.tangential = \"spring\"");
  }

  const std::pair<const char*, double> mus[] = {{"friction.SS", f.SS}, {"friction.LL", f.LL},
                                                {"friction.SL", f.SL}, {"friction.SW", f.SW},
                                                {"friction.LW", f.LW}};
  for (auto [path, mu] : mus) require(mu >= 0 && mu <= 10, rep, path, ">= 0 and <= 10", mu);
  // -1 (the default) is the one negative allowed: it means "the wall's value" (S_cap = SW).
  const std::pair<const char*, double> caps[] = {{"friction.S_cap", f.S_cap},
                                                 {"friction.L_cap", f.L_cap}};
  for (auto [path, mu] : caps)
    require((mu >= 0 && mu <= 10) || mu == -1.0, rep, path,
            ">= 0 and <= 10, or -1 for the wall value", mu);

  require(s.time.dt_fraction > 0 && s.time.dt_fraction <= 1, rep, "time.dt_fraction", "> 0 and <= 1",
          s.time.dt_fraction);
  require(s.time.rotations >= 0, rep, "time.rotations", ">= 0", s.time.rotations);
  require(s.time.max_overlap > 0 && s.time.max_overlap <= 1, rep, "time.max_overlap", "> 0 and <= 1",
          s.time.max_overlap);

  require(s.fill.insert_solid_fraction > 0 && s.fill.insert_solid_fraction < 0.55, rep,
          "fill.insert_solid_fraction", "> 0 and < 0.55", s.fill.insert_solid_fraction);
  require(s.fill.settle_energy > 0, rep, "fill.settle_energy", "> 0", s.fill.settle_energy);
  require(s.fill.max_settle_time >= 0, rep, "fill.max_settle_time", ">= 0", s.fill.max_settle_time);

  require(s.neighbour.skin > 0 && s.neighbour.skin <= 2 * g.small_radius, rep, "neighbour.skin",
          "> 0 and <= 2 x grains.small_radius = " + format_double(2 * g.small_radius),
          s.neighbour.skin);

  if (o.slices < 0 || o.slices > 100000)
    rep.fail("output.slices", "must be >= 0 (0 = auto) and <= 100000 (got " + std::to_string(o.slices) + ")");
  require(o.sample_interval > 0, rep, "output.sample_interval", "> 0", o.sample_interval);
  require(o.snapshot_interval > 0, rep, "output.snapshot_interval", "> 0", o.snapshot_interval);
  require(o.checkpoint_interval > 0, rep, "output.checkpoint_interval", "> 0", o.checkpoint_interval);
  require(o.core_fraction > 0 && o.core_fraction < 1, rep, "output.core_fraction", "> 0 and < 1",
          o.core_fraction);
  require(o.label_time >= 0, rep, "output.label_time", ">= 0", o.label_time);
  if (o.label_bins < 1)
    rep.fail("output.label_bins", "must be >= 1 (got " + std::to_string(o.label_bins) + ")");
  if (s.initial.settle && s.initial.from.empty())
    rep.fail("initial.settle", "applies only to grains read with initial.from (poured grains always settle)");
}

void read_table(const toml::table& root, Scene& scene, const Reporter& rep) {
  for (const auto& [k, node] : root) {
    std::string name(k.str());
    if (is_section(name)) {
      const toml::table* sec = node.as_table();
      if (!sec) rep.fail(name, "expected a section ([" + name + "]) (got " + type_name(node) + ")");
      for (const auto& [sk, snode] : *sec) {
        std::string path = name + "." + std::string(sk.str());
        const Field* f = find_field(name, sk.str());
        if (!f) rep.fail(path, "unknown key");
        read_value(snode, f->ref(scene), path, rep);
      }
    } else if (const Field* f = find_field("", name)) {
      read_value(node, f->ref(scene), name, rep);
    } else {
      rep.fail(name, node.is_table() ? "unknown section" : "unknown key");
    }
  }
}

}  // namespace

int Scene::slice_count() const {
  if (output.slices > 0) return output.slices;
  return std::max(1, static_cast<int>(std::round(drum.length / (2 * grains.small_radius))));
}

Scene parse_scene(const std::string& toml_text, const std::vector<std::string>& overrides,
                  const std::string& origin) {
  toml::table root;
  try {
    root = toml::parse(toml_text, origin);
  } catch (const toml::parse_error& e) {
    const auto& at = e.source().begin;
    throw SceneError(one_line(origin + ":" + std::to_string(at.line) + ":" + std::to_string(at.column) +
                              ": " + std::string(e.description())));
  }

  Reporter rep(origin);
  for (const std::string& o : overrides) apply_override(root, o, origin, rep);

  Scene scene;
  read_table(root, scene, rep);
  validate(scene, rep);

  scene.source_text = toml_text;
  if (!overrides.empty()) {
    if (!scene.source_text.empty() && scene.source_text.back() != '\n') scene.source_text += '\n';
    scene.source_text += "# overrides (--set):\n";
    for (const std::string& o : overrides) scene.source_text += "# " + one_line(o) + "\n";
  }
  return scene;
}

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  if (!in || !(text << in.rdbuf())) throw SceneError(path + ": cannot read scene file");
  return parse_scene(text.str(), overrides, path);
}

std::vector<std::pair<std::string, std::string>> scene_keys(const Scene& scene) {
  Scene copy = scene;  // Field::ref hands out mutable pointers; read them from a copy
  std::vector<std::pair<std::string, std::string>> keys;
  for (const Field* f : shown_fields(scene)) keys.emplace_back(path_of(*f), literal(f->ref(copy)));
  return keys;
}

std::string to_toml(const Scene& scene) {
  std::string out;
  std::string_view section;
  const auto fields = shown_fields(scene);
  auto keys = scene_keys(scene);
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const Field& f = *fields[i];
    if (f.section != section) {
      section = f.section;
      out += "\n[" + std::string(section) + "]\n";
    }
    out += std::string(f.key) + " = " + keys[i].second + "\n";
  }
  return out;
}

const char* name(Scaling s) {
  switch (s) {
    case Scaling::as_printed: return "as_printed";
    case Scaling::consistent: return "consistent";
    case Scaling::exact_restitution: return "exact_restitution";
  }
  return "?";
}

const char* name(Tangential t) {
  switch (t) {
    case Tangential::implicit: return "implicit";
    case Tangential::explicit_: return "explicit";
    case Tangential::spring: return "spring";
  }
  return "?";
}

const char* name(Axis a) {
  switch (a) {
    case Axis::caps: return "caps";
    case Axis::periodic: return "periodic";
  }
  return "?";
}

}  // namespace drumseg::dem
