// KeyReader: walks one TOML table of a scene against the keys the format knows. Every read
// records the key's source position, so a later range check (a ConfigError from a validating
// factory) can point at it, and Finish() refuses any key no read asked for. The controller and
// tire registries (config/registry.h) read their own keys through it.
#ifndef BRAKELAB_CONFIG_KEY_READER_H_
#define BRAKELAB_CONFIG_KEY_READER_H_

#include <toml++/toml.h>

#include <algorithm>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "brakelab/config/scene_loader.h"

namespace brakelab {

struct Pos {
  std::string file;
  int line = 1, column = 1;
};

inline Pos PosOf(const toml::node& n, const std::string& fallback_file) {
  const auto& src = n.source();
  Pos p;
  p.file = src.path ? *src.path : fallback_file;
  p.line = static_cast<int>(std::max<toml::source_index>(src.begin.line, 1));
  p.column = static_cast<int>(std::max<toml::source_index>(src.begin.column, 1));
  return p;
}

inline std::string TypeName(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a float";
    case toml::node_type::boolean:
      return "a boolean";
    default:
      return "a date/time";
  }
}

inline std::string Quote(const std::string& s) { return "'" + s + "'"; }

// Walks one TOML table against the keys the scene format knows. Every read records the key's
// source position, so later range checks (ConfigError from the factories) can point at it.
class KeyReader {
 public:
  KeyReader(const toml::table& table, std::string prefix, const std::string& file,
            std::map<std::string, Pos>& positions)
      : table_(table), prefix_(std::move(prefix)), file_(file), positions_(positions) {}

  [[noreturn]] void Fail(const toml::node& n, const std::string& key,
                         const std::string& msg) const {
    const Pos p = PosOf(n, file_);
    throw SceneError(p.file, p.line, p.column, key, msg);
  }

  std::string Full(std::string_view key) const { return prefix_ + std::string(key); }

  const toml::node* Get(std::string_view key) {
    known_.insert(std::string(key));
    const toml::node* n = table_.get(key);
    if (n) positions_[Full(key)] = PosOf(*n, file_);
    return n;
  }

  void Number(std::string_view key, double& out) {
    const toml::node* n = Get(key);
    if (!n) return;
    if (const auto* f = n->as_floating_point()) {
      out = f->get();
    } else if (const auto* i = n->as_integer()) {
      out = static_cast<double>(i->get());
    } else {
      Fail(*n, Full(key), "expected a number, got " + TypeName(*n));
    }
  }

  void Boolean(std::string_view key, bool& out) {
    const toml::node* n = Get(key);
    if (!n) return;
    const auto* b = n->as_boolean();
    if (!b) Fail(*n, Full(key), "expected a boolean, got " + TypeName(*n));
    out = b->get();
  }

  void Integer(std::string_view key, int& out) {
    const toml::node* n = Get(key);
    if (!n) return;
    const auto* i = n->as_integer();
    if (!i) Fail(*n, Full(key), "expected an integer, got " + TypeName(*n));
    if (i->get() < -1000000000 || i->get() > 1000000000) {
      Fail(*n, Full(key), "expected an integer of reasonable size");
    }
    out = static_cast<int>(i->get());
  }

  void String(std::string_view key, std::string& out, const std::vector<std::string>& allowed) {
    const toml::node* n = Get(key);
    if (!n) return;
    const auto* s = n->as_string();
    if (!s) Fail(*n, Full(key), "expected a string, got " + TypeName(*n));
    out = s->get();
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), out) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      Fail(*n, Full(key),
           "expected one of " + list + ", got " + Quote(out) + Suggest(out, allowed));
    }
  }

  void NumberArray(std::string_view key, std::vector<double>& out) {
    const toml::node* n = Get(key);
    if (!n) return;
    const auto* a = n->as_array();
    if (!a) Fail(*n, Full(key), "expected an array of numbers, got " + TypeName(*n));
    out.clear();
    for (const toml::node& e : *a) {
      if (const auto* f = e.as_floating_point()) {
        out.push_back(f->get());
      } else if (const auto* i = e.as_integer()) {
        out.push_back(static_cast<double>(i->get()));
      } else {
        Fail(e, Full(key), "expected an array of numbers, found " + TypeName(e));
      }
    }
  }

  // A string among `names`, stored as the enum whose value is its index there (the names lists
  // are written in enum order).
  template <typename E>
  void Enum(std::string_view key, E& out, const std::vector<std::string>& names) {
    std::string name = names.at(static_cast<size_t>(out));
    String(key, name, names);
    out = static_cast<E>(std::find(names.begin(), names.end(), name) - names.begin());
  }

  // An optional number: set only when the key is present.
  void OptionalNumber(std::string_view key, std::optional<double>& out) {
    if (!table_.get(key)) {
      Get(key);
      return;
    }
    double v = 0.0;
    Number(key, v);
    out = v;
  }

  const std::string& prefix() const { return prefix_; }
  const std::string& file() const { return file_; }
  std::map<std::string, Pos>& positions() { return positions_; }

  // A sub-table (or nullptr if absent); fails if the key holds something else.
  const toml::table* Table(std::string_view key) {
    const toml::node* n = Get(key);
    if (!n) return nullptr;
    const auto* t = n->as_table();
    if (!t) Fail(*n, Full(key), "expected a table, got " + TypeName(*n));
    return t;
  }

  // Refuses any key of this table that no read asked for.
  void Finish() const {
    for (const auto& [k, v] : table_) {
      const std::string key(k.str());
      if (known_.count(key)) continue;
      std::vector<std::string> options(known_.begin(), known_.end());
      Pos kp = PosOf(v, file_);  // the key's own position when toml++ recorded it
      if (k.source().begin.line) {
        kp.line = static_cast<int>(k.source().begin.line);
        kp.column = static_cast<int>(k.source().begin.column);
        if (k.source().path) kp.file = *k.source().path;
      }
      throw SceneError(kp.file, kp.line, kp.column, Full(key),
                       "unknown key" + Suggest(key, options, prefix_));
    }
  }

  static std::string Suggest(const std::string& got, const std::vector<std::string>& options,
                             const std::string& prefix = "") {
    size_t best = std::string::npos;
    std::string best_key;
    for (const auto& o : options) {
      const size_t d = EditDistance(got, o);
      if (d < best) {
        best = d;
        best_key = o;
      }
    }
    if (best_key.empty() || best > std::max<size_t>(2, got.size() / 3)) return "";
    return "; did you mean " + Quote(prefix + best_key) + "?";
  }

 private:
  const toml::table& table_;
  std::string prefix_;
  const std::string& file_;
  std::map<std::string, Pos>& positions_;
  std::set<std::string> known_;
};

}  // namespace brakelab

#endif  // BRAKELAB_CONFIG_KEY_READER_H_
