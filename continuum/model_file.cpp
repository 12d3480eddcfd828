#include "continuum/model_file.hpp"

#include "continuum/registry.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>

namespace drumseg::continuum {

namespace {

static_assert(std::is_same_v<long, std::int64_t>, "max_steps is read as a 64-bit integer");

using Ref = std::variant<double*, std::int64_t*, int*, bool*, Shape*, Method*>;

struct Key {
  const char* section;
  const char* name;
  Ref (*ref)(ModelFile&);
};

#define DRUMSEG_KEY(sec, key, member) Key{sec, key, [](ModelFile& f) -> Ref { return &f.member; }}
const Key kKeys[] = {
    DRUMSEG_KEY("drum", "length", grid.length),
    DRUMSEG_KEY("drum", "rotation_rate", rotation_rate),
    DRUMSEG_KEY("grid", "cells", grid.cells),
    DRUMSEG_KEY("initial", "shape", initial.shape),
    DRUMSEG_KEY("initial", "mean", initial.mean),
    DRUMSEG_KEY("initial", "noise", initial.noise),
    DRUMSEG_KEY("initial", "seed", initial.seed),
    DRUMSEG_KEY("initial", "mode", initial.mode),
    DRUMSEG_KEY("initial", "amplitude", initial.amplitude),
    DRUMSEG_KEY("solver", "method", solver.method),
    DRUMSEG_KEY("solver", "rtol", solver.rtol),
    DRUMSEG_KEY("solver", "atol", solver.atol),
    DRUMSEG_KEY("solver", "max_steps", solver.max_steps),
    DRUMSEG_KEY("solver", "analytic_jacobian", solver.analytic_jacobian),
    DRUMSEG_KEY("solver", "dt", solver.dt),
    DRUMSEG_KEY("solver", "allow_unstable", solver.allow_unstable),
    DRUMSEG_KEY("solver", "rotations", rotations),
    DRUMSEG_KEY("solver", "output_interval", output_interval),
};
#undef DRUMSEG_KEY

const std::pair<Shape, const char*> kShapes[] = {{Shape::random, "random"}, {Shape::mode, "mode"}, {Shape::step, "step"}};
const std::pair<Method, const char*> kMethods[] = {
    {Method::cvode, "cvode"}, {Method::arkode, "arkode"}, {Method::explicit_rk4, "explicit"}};

template <class E, std::size_t N>
const char* choice_name(const std::pair<E, const char*> (&table)[N], E e) {
  for (const auto& [v, n] : table)
    if (v == e) return n;
  return "?";
}

std::string format_double(double v) {
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, end);
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

std::string one_line(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s;
}

// Errors read "<origin>: <path>: <reason>"; a key that a --set gave names that --set as its origin.
struct Reporter {
  std::string file;
  std::set<std::string> from_command_line;
  [[noreturn]] void fail(const std::string& path, const std::string& reason) const {
    throw ModelFileError(one_line((from_command_line.count(path) ? "--set " + path : file) + ": " + path + ": " + reason));
  }
};

template <class E, std::size_t N>
void read_choice(const toml::node& n, E* out, const std::pair<E, const char*> (&table)[N], const std::string& path,
                 const Reporter& rep) {
  std::string allowed;
  for (const auto& [v, name] : table) allowed += (allowed.empty() ? "" : ", ") + std::string(name);
  const auto s = n.value<std::string>();
  if (s)
    for (const auto& [v, name] : table)
      if (*s == name) {
        *out = v;
        return;
      }
  rep.fail(path, "must be one of " + allowed);
}

double read_number(const toml::node& n, const std::string& path, const Reporter& rep) {
  if (!n.is_number()) rep.fail(path, "expected a number");
  const double v = *n.value<double>();
  if (!std::isfinite(v)) rep.fail(path, "must be finite");
  return v;
}

void read_value(const toml::node& n, Ref ref, const std::string& path, const Reporter& rep) {
  std::visit(
      [&](auto* p) {
        using T = std::remove_pointer_t<decltype(p)>;
        if constexpr (std::is_same_v<T, double>) {
          *p = read_number(n, path, rep);
        } else if constexpr (std::is_same_v<T, bool>) {
          if (!n.is_boolean()) rep.fail(path, "expected true or false");
          *p = *n.value<bool>();
        } else if constexpr (std::is_same_v<T, std::int64_t> || std::is_same_v<T, int>) {
          if (!n.is_integer()) rep.fail(path, "expected an integer");
          const std::int64_t v = *n.value<std::int64_t>();
          if (v < std::numeric_limits<T>::min() || v > std::numeric_limits<T>::max()) rep.fail(path, "out of range");
          *p = static_cast<T>(v);
        } else if constexpr (std::is_same_v<T, Shape>) {
          read_choice(n, p, kShapes, path, rep);
        } else {
          read_choice(n, p, kMethods, path, rep);
        }
      },
      ref);
}

std::variant<double, std::string> value_of(Ref ref) {
  return std::visit(
      [](auto* p) -> std::variant<double, std::string> {
        using T = std::remove_pointer_t<decltype(p)>;
        if constexpr (std::is_same_v<T, Shape>) return std::string(choice_name(kShapes, *p));
        else if constexpr (std::is_same_v<T, Method>) return std::string(choice_name(kMethods, *p));
        else return static_cast<double>(*p);
      },
      ref);
}

// The TOML text of a value: choices quoted, flags as true/false, counts as integers.
std::string literal(Ref ref) {
  const auto v = value_of(ref);
  if (const auto* text = std::get_if<std::string>(&v)) return "\"" + *text + "\"";
  const double d = std::get<double>(v);
  if (std::holds_alternative<bool*>(ref)) return d != 0 ? "true" : "false";
  if (std::holds_alternative<double*>(ref)) return format_double(d);
  return std::to_string(static_cast<std::int64_t>(d));
}

void apply_override(toml::table& root, const std::string& text, Reporter& rep) {
  const auto eq = text.find('=');
  const std::string path = eq == std::string::npos ? "" : text.substr(0, eq);
  if (path.empty() || path.find(' ') != std::string::npos)
    throw ModelFileError(one_line("--set \"" + text + "\": expected key=value or section.key=value"));
  const std::string value = text.substr(eq + 1);
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    parsed.insert("v", value);  // bare text is a string: method=arkode needs no quotes
  }
  rep.from_command_line.insert(path);
  const auto dot = path.find('.');
  toml::table* target = &root;
  if (dot != std::string::npos) {
    const std::string section = path.substr(0, dot);
    if (!root.contains(section)) root.insert(section, toml::table{});
    target = root.get(section)->as_table();
    if (!target) rep.fail(section, "expected a section");
  }
  target->insert_or_assign(path.substr(dot == std::string::npos ? 0 : dot + 1), *parsed.get("v"));
}

void require(bool ok, const Reporter& rep, const std::string& path, const std::string& rule, double got) {
  if (!ok) rep.fail(path, "must be " + rule + " (got " + format_double(got) + ")");
}

void validate(const ModelFile& f, const Reporter& rep) {
  require(f.grid.length > 0, rep, "drum.length", "> 0", f.grid.length);
  require(f.rotation_rate > 0, rep, "drum.rotation_rate", "> 0", f.rotation_rate);
  // The conserved operator's stencil reaches two cells either side.
  require(f.grid.cells >= 4, rep, "grid.cells", ">= 4", f.grid.cells);
  require(f.initial.noise >= 0, rep, "initial.noise", ">= 0", f.initial.noise);
  require(f.initial.mode >= 0 && f.initial.mode <= f.grid.cells, rep, "initial.mode", ">= 0 and <= grid.cells",
          f.initial.mode);
  require(f.solver.rtol > 0, rep, "solver.rtol", "> 0", f.solver.rtol);
  require(f.solver.atol > 0, rep, "solver.atol", "> 0", f.solver.atol);
  require(f.solver.max_steps > 0, rep, "solver.max_steps", "> 0", static_cast<double>(f.solver.max_steps));
  require(f.solver.dt >= 0, rep, "solver.dt", ">= 0 (0: half the stability limit)", f.solver.dt);
  require(f.rotations > 0, rep, "solver.rotations", "> 0", f.rotations);
  require(f.output_interval > 0 && f.output_interval <= f.rotations, rep, "solver.output_interval",
          "> 0 and <= solver.rotations", f.output_interval);
}

void read_parameters(const toml::table& root, ModelFile& f, Model& model, const Reporter& rep) {
  for (const Parameter& q : model.parameter_list()) {
    double v = q.value;
    if (const toml::node* n = root.get(q.name)) {
      if (q.rule == Parameter::Rule::flag) {
        if (!n->is_boolean()) rep.fail(q.name, "expected true or false");
        v = *n->value<bool>() ? 1.0 : 0.0;
      } else {
        v = read_number(*n, q.name, rep);
      }
    }
    if (q.rule == Parameter::Rule::positive) require(v > 0, rep, q.name, "> 0", v);
    if (q.rule == Parameter::Rule::non_negative) require(v >= 0, rep, q.name, ">= 0", v);
    if (q.rule == Parameter::Rule::fraction) require(v > 0 && v < 1, rep, q.name, "> 0 and < 1", v);
    f.parameters.emplace_back(q.name, v);
  }
  for (const auto& [key, node] : root) {
    const std::string k(key.str());
    if (k == "model" || node.is_table()) continue;
    if (model.parameter_index(k) < 0) rep.fail(k, "unknown key (not a parameter of " + f.model + ")");
  }
}

}  // namespace

std::unique_ptr<Model> ModelFile::make_model() const {
  std::unique_ptr<Model> m = continuum::make_model(model, grid);
  for (const auto& [name, value] : parameters) m->set_parameter(name, value);
  return m;
}

std::vector<double> ModelFile::output_times() const {
  std::vector<double> t;
  const auto frames = static_cast<long>(std::floor(rotations / output_interval * (1 + 1e-12)));
  for (long k = 1; k <= frames; ++k) t.push_back(k * output_interval);
  if (t.empty() || t.back() < rotations * (1 - 1e-12)) t.push_back(rotations);
  return t;
}

std::vector<std::pair<std::string, std::variant<double, std::string>>> ModelFile::keys() const {
  std::vector<std::pair<std::string, std::variant<double, std::string>>> out;
  out.emplace_back("model", model);
  for (const auto& [name, value] : parameters) out.emplace_back(name, value);
  ModelFile& self = const_cast<ModelFile&>(*this);
  for (const Key& k : kKeys) out.emplace_back(std::string(k.section) + "." + k.name, value_of(k.ref(self)));
  return out;
}

std::string ModelFile::canonical_toml() const {
  std::ostringstream out;
  out << "model = \"" << model << "\"\n";
  const auto defaults = continuum::make_model(model, grid);
  for (const auto& [name, value] : parameters) {
    const bool flag = defaults->parameter_list()[defaults->parameter_index(name)].rule == Parameter::Rule::flag;
    out << name << " = " << (flag ? (value != 0 ? "true" : "false") : format_double(value)) << "\n";
  }
  ModelFile& self = const_cast<ModelFile&>(*this);
  std::string section;
  for (const Key& k : kKeys) {
    if (k.section != section) out << "\n[" << (section = k.section) << "]\n";
    out << k.name << " = " << literal(k.ref(self)) << "\n";
  }
  return out.str();
}

ModelFile parse_model_file(const std::string& text, const std::vector<std::string>& overrides,
                           const std::string& origin) {
  toml::table root;
  try {
    root = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw ModelFileError(one_line(origin + ":" + std::to_string(b.line) + ":" + std::to_string(b.column) + ": " +
                                  std::string(e.description())));
  }
  Reporter rep{origin, {}};
  for (const std::string& o : overrides) apply_override(root, o, rep);

  ModelFile f;
  f.path = origin;
  f.source_text = text;
  for (const std::string& o : overrides) f.source_text += "\n# --set " + o;
  const toml::node* name = root.get("model");
  if (!name) rep.fail("model", "missing (one of the registered models)");
  if (!name->is_string()) rep.fail("model", "expected a string");
  f.model = *name->value<std::string>();
  for (const auto& [key, node] : root) {
    const std::string section(key.str());
    if (!node.is_table()) continue;
    bool known_section = false;
    for (const Key& k : kKeys) known_section = known_section || section == k.section;
    if (!known_section) rep.fail(section, "unknown section");
    for (const auto& [sub, value] : *node.as_table()) {
      const std::string path = section + "." + std::string(sub.str());
      const Key* found = nullptr;
      for (const Key& k : kKeys)
        if (section == k.section && sub.str() == k.name) found = &k;
      if (!found) rep.fail(path, "unknown key");
      read_value(value, found->ref(f), path, rep);
    }
  }
  std::unique_ptr<Model> model;
  try {
    model = make_model(f.model, f.grid);
  } catch (const std::invalid_argument& e) {
    rep.fail("model", e.what());
  }
  read_parameters(root, f, *model, rep);
  validate(f, rep);
  return f;
}

ModelFile read_model_file(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path);
  if (!in) throw ModelFileError(path + ": cannot read the model file");
  std::stringstream text;
  text << in.rdbuf();
  return parse_model_file(text.str(), overrides, path);
}

std::vector<double> initial_state(const ModelFile& file, const Model& model) {
  const InitialSpec& in = file.initial;
  const int n = file.grid.cells;
  std::vector<double> u(n, in.mean);
  if (in.shape == Shape::random) {
    // splitmix64: the same numbers on every platform, unlike the standard distributions.
    std::uint64_t state = static_cast<std::uint64_t>(in.seed);
    auto next = [&]() {
      std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
      return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
    };
    double sum = 0;
    for (double& v : u) sum += (v = in.noise * (2 * next() - 1));
    for (double& v : u) v += in.mean - sum / n;
  } else if (in.shape == Shape::mode) {
    for (int i = 0; i < n; ++i)
      u[i] += in.amplitude * std::cos(in.mode * std::numbers::pi * file.grid.centre(i) / file.grid.length);
  } else {
    for (int i = 0; i < n; ++i) u[i] += (2 * i < n ? -in.amplitude : in.amplitude);
  }
  std::vector<double> y(model.size());
  model.state_from_profile(u, y);
  return y;
}

}  // namespace drumseg::continuum
