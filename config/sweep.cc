#include "brakelab/config/sweep.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>

namespace brakelab {
namespace {

struct At {
  std::string file;
  int line, column;
};

At PosOf(const toml::node& n, const std::string& file) {
  const auto& s = n.source();
  return {s.path ? *s.path : file, static_cast<int>(std::max<toml::source_index>(s.begin.line, 1)),
          static_cast<int>(std::max<toml::source_index>(s.begin.column, 1))};
}

[[noreturn]] void Fail(const toml::node& n, const std::string& file, const std::string& key,
                       const std::string& msg) {
  const At a = PosOf(n, file);
  throw SceneError(a.file, a.line, a.column, key, msg);
}

// Shortest round-trip decimal: valid TOML for every finite double.
std::string NumberText(double x) {
  std::ostringstream os;
  os.precision(17);
  os << x;
  std::string s = os.str();
  return s;
}

std::string ValueText(const toml::node& n, const std::string& file, const std::string& key) {
  if (const auto* s = n.as_string()) {
    // A TOML basic string: "..." with \\, \" and control characters escaped.
    std::string out = "\"";
    for (unsigned char c : s->get()) {
      if (c == '"' || c == '\\') {
        out += '\\';
        out += static_cast<char>(c);
      } else if (c < 0x20 || c == 0x7f) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\u%04x", c);
        out += buf;
      } else {
        out += static_cast<char>(c);
      }
    }
    return out + "\"";
  }
  if (const auto* i = n.as_integer()) return std::to_string(i->get());
  if (const auto* f = n.as_floating_point()) return NumberText(f->get());
  if (const auto* b = n.as_boolean()) return b->get() ? "true" : "false";
  Fail(n, file, key, "expected a number, a string or a boolean value");
}

double Num(const toml::node* n, const std::string& file, const std::string& key) {
  if (!n) return std::numeric_limits<double>::quiet_NaN();
  if (const auto* f = n->as_floating_point()) return f->get();
  if (const auto* i = n->as_integer()) return static_cast<double>(i->get());
  Fail(*n, file, key, "expected a number");
}

struct Axis {
  std::string key;
  const toml::node* node;
  std::vector<std::string> values;
  std::vector<std::pair<int, int>> positions;  // per value (a range: the range's own position)
};

// The loader's wording for a value of the wrong TOML type: "expected a number, got a string"
// (scene_loader.cc, TypeName). A value error reads differently: "..., got 'icee'; did you mean".
bool IsTypeError(const std::string& message) {
  const bool expects_type =
      message.rfind("expected a ", 0) == 0 || message.rfind("expected an ", 0) == 0;
  const size_t got = message.find(", got a");
  const size_t found = message.find(", found a");
  const size_t at = got != std::string::npos ? got : found;
  return expects_type && at != std::string::npos &&
         message.find_first_of("';", at) == std::string::npos;
}

std::pair<int, int> LineColumn(const toml::node& n) {
  const At a = PosOf(n, "");
  return {a.line, a.column};
}

// The TOML type of a value as ValueText writes it: string, boolean, float or integer.
char ValueKind(const std::string& v) {
  if (!v.empty() && v.front() == '"') return 's';
  if (v == "true" || v == "false") return 'b';
  return v.find_first_of(".eEin") != std::string::npos ? 'f' : 'i';
}

// The dotted scene keys a `--set` text writes (a table value writes each of its leaves).
std::vector<std::string> OverrideKeys(const std::string& text) {
  const std::string key = text.substr(0, text.find('='));
  toml::table t;
  try {
    t = toml::parse(text);
  } catch (const toml::parse_error&) {
    try {
      t = toml::parse(key + "= 0");  // a bare-word value (road.surface=ice): only the key counts
    } catch (const toml::parse_error&) {
      return {};  // the scene loader refuses it with its position
    }
  }
  std::vector<std::string> out;
  std::function<void(const toml::table&, const std::string&)> leaves =
      [&](const toml::table& tab, const std::string& prefix) {
        for (const auto& [k, v] : tab) {
          const std::string name = prefix + std::string(k.str());
          if (const auto* sub = v.as_table()) {
            leaves(*sub, name + ".");
          } else {
            out.push_back(name);
          }
        }
      };
  leaves(t, "");
  return out;
}

// {from, to, steps} (inclusive linspace) or {from, to, step}.
std::vector<std::string> RangeValues(const toml::table& t, const std::string& file,
                                     const std::string& key) {
  for (const auto& [k, v] : t) {
    const std::string name(k.str());
    if (name != "from" && name != "to" && name != "steps" && name != "step") {
      Fail(v, file, key + "." + name,
           "unknown range key; a range is {from, to, steps} or {from, to, step}");
    }
  }
  const double from = Num(t.get("from"), file, key + ".from");
  const double to = Num(t.get("to"), file, key + ".to");
  if (!std::isfinite(from) || !std::isfinite(to)) Fail(t, file, key, "expected finite from and to");
  std::vector<std::string> out;
  if (const toml::node* s = t.get("steps")) {
    const auto* i = s->as_integer();
    if (!i || i->get() < 1 || i->get() > 1000000)
      Fail(*s, file, key + ".steps", "expected an integer in [1, 1000000]");
    const long n = static_cast<long>(i->get());
    for (long k = 0; k < n; ++k)
      out.push_back(NumberText(n == 1 ? from : from + (to - from) * k / (n - 1)));
  } else if (const toml::node* st = t.get("step")) {
    const double step = Num(st, file, key + ".step");
    if (!(step > 0) || !std::isfinite(step))
      Fail(*st, file, key + ".step", "expected a number > 0");
    const double n = std::floor((to - from) / step * (1 + 1e-12)) + 1;
    if (!(n >= 1) || n > 1e6) Fail(t, file, key, "expected from <= to and at most 1000000 values");
    for (long k = 0; k < static_cast<long>(n); ++k) out.push_back(NumberText(from + k * step));
  } else {
    Fail(t, file, key, "expected steps or step in the range");
  }
  return out;
}

// Flattens [axes] into dotted scene keys; a table holding `from` is a range, not a sub-table.
void CollectAxes(const toml::table& t, const std::string& prefix, const std::string& file,
                 std::vector<Axis>& out) {
  for (const auto& [k, v] : t) {
    const std::string key = prefix + std::string(k.str());
    if (const auto* sub = v.as_table()) {
      if (sub->contains("from")) {
        Axis a{key, &v, RangeValues(*sub, file, key), {}};
        a.positions.assign(a.values.size(), LineColumn(v));
        out.push_back(std::move(a));
      } else {
        CollectAxes(*sub, key + ".", file, out);
      }
    } else if (const auto* arr = v.as_array()) {
      if (arr->empty()) Fail(v, file, key, "expected a non-empty list of values");
      Axis a{key, &v, {}, {}};
      for (const toml::node& e : *arr) {
        a.values.push_back(ValueText(e, file, key));
        a.positions.push_back(LineColumn(e));
      }
      out.push_back(std::move(a));
    } else {
      Fail(v, file, key, "expected a list of values or a range {from, to, steps}");
    }
  }
}

// splitmix64: a seeded, platform-independent stream per run (std distributions are not portable).
struct Rng {
  std::uint64_t s;
  std::uint64_t Next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  double Normal() {  // Box–Muller
    const double u1 = 1.0 - Uniform(), u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }
};

struct Distribution {
  std::string key, kind;
  const toml::node* node = nullptr;
  double a = 0, b = 0;
  std::vector<std::string> choices;
  std::vector<std::pair<int, int>> choice_positions;  // where each choice is written
};

Distribution ReadDistribution(const std::string& key, const toml::node& v,
                              const std::string& file) {
  const auto* t = v.as_table();
  if (!t || t->size() != 1) {
    Fail(v, file, key,
         "expected one of {uniform = [a, b]}, {loguniform = [a, b]}, {normal = [mean, sd]}, "
         "{choice = [...]}");
  }
  const auto it = t->begin();  // keep the iterator: its proxy pair lives inside it
  const toml::node& spec = it->second;
  Distribution d;
  d.key = key;
  d.kind = std::string(it->first.str());
  d.node = &v;
  const auto* arr = spec.as_array();
  if (!arr) Fail(spec, file, key + "." + d.kind, "expected an array");
  if (d.kind == "choice") {
    if (arr->empty()) Fail(spec, file, key + ".choice", "expected a non-empty list");
    for (const toml::node& e : *arr) {
      d.choices.push_back(ValueText(e, file, key));
      d.choice_positions.push_back(LineColumn(e));
    }
    return d;
  }
  if (d.kind != "uniform" && d.kind != "loguniform" && d.kind != "normal") {
    Fail(spec, file, key + "." + d.kind, "expected uniform, loguniform, normal or choice");
  }
  if (arr->size() != 2) Fail(spec, file, key + "." + d.kind, "expected two numbers");
  d.a = Num(arr->get(0), file, key);
  d.b = Num(arr->get(1), file, key);
  if (!std::isfinite(d.a) || !std::isfinite(d.b)) Fail(spec, file, key, "expected finite numbers");
  if ((d.kind == "uniform" || d.kind == "loguniform") && !(d.a <= d.b))
    Fail(spec, file, key, "expected a <= b");
  if (d.kind == "loguniform" && !(d.a > 0)) Fail(spec, file, key, "expected 0 < a <= b");
  if (d.kind == "normal" && !(d.b >= 0)) Fail(spec, file, key, "expected sd >= 0");
  return d;
}

std::string Draw(const Distribution& d, Rng& rng) {
  if (d.kind == "choice") return d.choices[rng.Next() % d.choices.size()];
  if (d.kind == "uniform") return NumberText(d.a + (d.b - d.a) * rng.Uniform());
  if (d.kind == "loguniform")
    return NumberText(std::exp(std::log(d.a) + (std::log(d.b) - std::log(d.a)) * rng.Uniform()));
  return NumberText(d.a + d.b * rng.Normal());
}

std::uint64_t Fnv(std::uint64_t h, std::string_view s) {
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h ^ 0xff;
}

}  // namespace

std::vector<std::string> SweepRun::Overrides() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : values) out.push_back(k + "=" + v);
  return out;
}

Sweep LoadSweepFromString(std::string_view text, const std::string& file,
                          const std::string& base_dir, const std::vector<std::string>& overrides) {
  toml::table root;
  try {
    root = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    throw SceneError(file, static_cast<int>(e.source().begin.line),
                     static_cast<int>(e.source().begin.column), "",
                     "TOML syntax error: " + std::string(e.description()));
  }
  Sweep sw;
  sw.source = file;
  sw.base_overrides = overrides;
  for (const auto& [k, v] : root) {
    const std::string key(k.str());
    if (key != "base" && key != "axes" && key != "samples" && key != "seed" &&
        key != "distributions" && key != "description") {
      const std::vector<std::string> known = {"base", "axes",          "samples",
                                              "seed", "distributions", "description"};
      std::string best;
      size_t bd = 99;
      for (const auto& o : known) {
        if (EditDistance(key, o) < bd) bd = EditDistance(key, o), best = o;
      }
      Fail(v, file, key,
           "unknown key" + (bd <= 2 ? "; did you mean '" + best + "'?" : std::string()));
    }
  }
  const toml::node* base = root.get("base");
  if (!base || !base->is_string()) {
    if (base) Fail(*base, file, "base", "expected a string: the base scene path");
    throw SceneError(file, 1, 1, "base", "expected base = \"scene path\"");
  }
  std::filesystem::path bp(base->as_string()->get());
  if (bp.is_relative()) bp = std::filesystem::path(base_dir) / bp;
  sw.base_path = bp.lexically_normal().string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(sw.base_path, ec)) {
    Fail(*base, file, "base", "an existing scene file, not found: " + sw.base_path);
  }

  const toml::node* axes = root.get("axes");
  const toml::node* samples = root.get("samples");
  if (axes && samples) Fail(*samples, file, "samples", "either [axes] or samples, not both");
  if (!axes && !samples) throw SceneError(file, 1, 1, "axes", "expected [axes] or samples = N");

  std::vector<Axis> grid;
  std::vector<Distribution> dists;
  std::vector<const toml::node*> column_nodes;  // where each axis is written, for messages
  if (axes) {
    if (!axes->is_table()) Fail(*axes, file, "axes", "expected a table");
    CollectAxes(*axes->as_table(), "", file, grid);
    // toml++ tables iterate in key order; the file's order is what a user reads, so the columns
    // and the odometer (last axis fastest) follow it.
    std::stable_sort(grid.begin(), grid.end(), [](const Axis& a, const Axis& b) {
      return LineColumn(*a.node) < LineColumn(*b.node);
    });
    if (grid.empty()) Fail(*axes, file, "axes", "expected at least one axis");
    double total = 1;
    for (const Axis& a : grid) total *= static_cast<double>(a.values.size());
    if (total > 1e6) Fail(*axes, file, "axes", "at most 1 000 000 runs (shard larger studies)");
    for (const Axis& a : grid) {
      sw.columns.push_back(a.key);
      column_nodes.push_back(a.node);
    }
    std::vector<size_t> idx(grid.size(), 0);
    for (long id = 0; id < static_cast<long>(total); ++id) {
      SweepRun run;
      run.id = id;
      for (size_t i = 0; i < grid.size(); ++i) {
        run.values.emplace_back(grid[i].key, grid[i].values[idx[i]]);
        run.positions.push_back(grid[i].positions[idx[i]]);
      }
      sw.runs.push_back(std::move(run));
      for (size_t i = grid.size(); i-- > 0;) {  // last axis fastest
        if (++idx[i] < grid[i].values.size()) break;
        idx[i] = 0;
      }
    }
  } else {
    const auto* n = samples->as_integer();
    if (!n || n->get() < 1 || n->get() > 1000000)
      Fail(*samples, file, "samples", "expected an integer in [1, 1000000]");
    std::uint64_t seed = 1;
    if (const toml::node* s = root.get("seed")) {
      const auto* si = s->as_integer();
      if (!si || si->get() < 0) Fail(*s, file, "seed", "expected an integer >= 0");
      seed = static_cast<std::uint64_t>(si->get());
    }
    const toml::node* dn = root.get("distributions");
    if (!dn || !dn->is_table() || dn->as_table()->empty()) {
      if (dn) Fail(*dn, file, "distributions", "expected a table of key = {distribution}");
      Fail(*samples, file, "distributions", "expected a [distributions] table with samples");
    }
    // Flatten like [axes]: a table with one of the distribution names is a leaf.
    std::function<void(const toml::table&, const std::string&)> collect =
        [&](const toml::table& t, const std::string& prefix) {
          for (const auto& [k, v] : t) {
            const std::string key = prefix + std::string(k.str());
            const auto* sub = v.as_table();
            if (sub && !sub->contains("uniform") && !sub->contains("normal") &&
                !sub->contains("choice") && !sub->contains("loguniform")) {
              collect(*sub, key + ".");
            } else {
              dists.push_back(ReadDistribution(key, v, file));
            }
          }
        };
    collect(*dn->as_table(), "");
    std::stable_sort(dists.begin(), dists.end(), [](const Distribution& a, const Distribution& b) {
      return LineColumn(*a.node) < LineColumn(*b.node);
    });
    for (const Distribution& d : dists) {
      sw.columns.push_back(d.key);
      column_nodes.push_back(d.node);
    }
    for (long id = 0; id < n->get(); ++id) {
      Rng rng{seed * 0x100000001B3ull + static_cast<std::uint64_t>(id) * 0x9E3779B97F4A7C15ull};
      SweepRun run;
      run.id = id;
      for (const Distribution& d : dists) {
        run.values.emplace_back(d.key, Draw(d, rng));
        run.positions.push_back(LineColumn(*d.node));
      }
      sw.runs.push_back(std::move(run));
    }
  }

  // A --set on a key the sweep varies would be replaced in every run, silently.
  for (const std::string& o : overrides) {
    for (const std::string& key : OverrideKeys(o)) {
      for (size_t i = 0; i < sw.columns.size(); ++i) {
        const std::string& c = sw.columns[i];
        if (key != c && c.rfind(key + ".", 0) != 0 && key.rfind(c + ".", 0) != 0) continue;
        const auto [line, column] = LineColumn(*column_nodes[i]);
        throw SceneError("--set " + o, 1, 1, key,
                         std::string("is ") + (axes ? "an axis of" : "drawn by") + " this sweep (" +
                             c + " at " + file + ":" + std::to_string(line) + ":" +
                             std::to_string(column) +
                             "): every run would replace the --set; drop one of them");
      }
    }
  }

  // Every axis must name a scene key, and every one of its values must have the key's type
  // (docs/running.md "Sweeps": a value of the wrong type refuses the whole file). The base scene is
  // loaded with the first value of each TOML type an axis holds (integer, float, string,
  // boolean): at most four loads per axis. Only those are input errors here; a value out of
  // range (a random draw below zero, say) belongs to its run, which fails and is recorded.
  std::vector<std::vector<std::pair<std::string, std::pair<int, int>>>> values(sw.columns.size());
  for (size_t i = 0; i < sw.columns.size(); ++i) {
    if (!grid.empty()) {
      for (size_t k = 0; k < grid[i].values.size(); ++k) {
        values[i].emplace_back(grid[i].values[k], grid[i].positions[k]);
      }
    } else if (dists[i].kind == "choice") {
      for (size_t k = 0; k < dists[i].choices.size(); ++k) {
        values[i].emplace_back(dists[i].choices[k], dists[i].choice_positions[k]);
      }
    } else {
      values[i].emplace_back(sw.runs.front().values[i].second, sw.runs.front().positions[i]);
    }
  }
  std::optional<bool> base_loads;
  auto base_alone_loads = [&] {
    if (!base_loads) {
      try {
        LoadScene(sw.base_path, overrides);
        base_loads = true;
      } catch (const SceneError&) {
        base_loads = false;
      }
    }
    return *base_loads;
  };
  for (size_t i = 0; i < sw.columns.size(); ++i) {
    std::string kinds_seen;
    for (const auto& [value, position] : values[i]) {
      const char kind = ValueKind(value);
      if (kinds_seen.find(kind) != std::string::npos) continue;
      kinds_seen += kind;
      std::vector<std::string> o = overrides;
      o.push_back(sw.columns[i] + "=" + value);
      try {
        LoadScene(sw.base_path, o);
      } catch (const SceneError& e) {
        const bool on_axis = e.file().rfind("--set " + sw.columns[i] + "=", 0) == 0;
        const bool unknown = e.message().rfind("unknown key", 0) == 0;
        if (on_axis && unknown) {
          Fail(*column_nodes[i], file, e.key(), "not a scene key (" + e.message() + ")");
        }
        if (on_axis && IsTypeError(e.message())) {
          throw SceneError(file, position.first, position.second, e.key(), e.message());
        }
        // Blamed elsewhere (the base file, a --set given to the sweep): an input error only if
        // the base scene is refused without this value too; else the value's run fails.
        if (!on_axis && !base_alone_loads()) throw;
      }
    }
  }

  std::uint64_t h = Fnv(1469598103934665603ull, ReadSceneFile(sw.base_path));
  for (const auto& o : overrides) h = Fnv(h, o);
  for (const SweepRun& r : sw.runs) {
    for (const auto& o : r.Overrides()) h = Fnv(h, o);
  }
  sw.fingerprint = h;
  return sw;
}

Scene LoadSweepRunScene(const Sweep& sw, const SweepRun& r) {
  std::vector<std::string> o = sw.base_overrides;
  const std::vector<std::string> mine = r.Overrides();
  o.insert(o.end(), mine.begin(), mine.end());
  try {
    return LoadScene(sw.base_path, o);
  } catch (const SceneError& e) {
    // The loader names an override's source "--set key=value" (scene_loader.cc).
    for (size_t i = 0; i < mine.size() && i < r.positions.size(); ++i) {
      if (e.file() == "--set " + mine[i]) {
        throw SceneError(
            sw.source, r.positions[i].first, r.positions[i].second, e.key(),
            e.message() + " (run " + std::to_string(r.id) + ": " + r.values[i].second + ")");
      }
    }
    throw;
  }
}

Sweep LoadSweep(const std::string& path, const std::vector<std::string>& overrides) {
  return LoadSweepFromString(ReadSceneFile(path), path,
                             std::filesystem::path(path).parent_path().string(), overrides);
}

bool LooksLikeSweep(const std::string& path) {
  try {
    const toml::table t = toml::parse(ReadSceneFile(path), path);
    return t.contains("base");
  } catch (...) {
    return false;
  }
}

std::vector<SweepRun> ShardRuns(const Sweep& sweep, int k, int m) {
  std::vector<SweepRun> out;
  for (const SweepRun& r : sweep.runs) {
    if (r.id % m == k - 1) out.push_back(r);
  }
  return out;
}

}  // namespace brakelab
