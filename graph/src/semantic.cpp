// The semantic checks of a graph file (see semantic.hpp).
#include "semantic.hpp"

#include <algorithm>
#include <functional>
#include <regex>

namespace rgbdflow::detail {

namespace {

constexpr std::size_t kDefaultQueue = 4;
// Graph and node names: printable identifiers of bounded length (metrics, telemetry, DOT).
constexpr std::size_t kMaxNameLength = 64;

// Why `name` is not a valid graph or node name, or "".
std::string name_problem(const std::string& name) {
  static const std::regex kName("^[A-Za-z_][A-Za-z0-9_-]*$");
  if (name.size() > kMaxNameLength)
    return "longer than " + std::to_string(kMaxNameLength) + " characters (" + std::to_string(name.size()) +
           ")";
  if (!std::regex_match(name, kName))
    return "expected letters, digits, '_' or '-', starting with a letter or '_' (at most " +
           std::to_string(kMaxNameLength) + " characters)";
  return {};
}

// `s` for a message: control characters escaped, cut after 40 characters.
std::string printable(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size() && i < 40; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c == '\n') {
      out += "\\n";
    } else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  if (s.size() > 40) out += "...";
  return out;
}

// `v[key]` when `v` is a mapping that has it, else nullptr.
const json* get(const json* v, const char* key) {
  if (!v || !v->is_object()) return nullptr;
  const auto it = v->find(key);
  return it == v->end() ? nullptr : &*it;
}

// Queue settings. Their ranges are the schema's to check: a graph with any problem
// is not returned, so what is built from a refused value is never used.
std::optional<std::size_t> queue_of(const json* v) {
  if (!v || !v->is_number_integer()) return std::nullopt;
  return static_cast<std::size_t>(v->get<std::int64_t>());
}
std::optional<QueuePolicy> policy_of(const json* v) {
  for (auto p : {QueuePolicy::kBlock, QueuePolicy::kDropOldest, QueuePolicy::kLatest})
    if (v && *v == queue_policy_name(p)) return p;
  return std::nullopt;
}
std::optional<AlignBy> align_of(const json* v) {
  for (auto a : {AlignBy::kSeq, AlignBy::kStamp, AlignBy::kAny})
    if (v && *v == align_by_name(a)) return a;
  return std::nullopt;
}

std::string port_list(const std::vector<PortSpec>& ports) {
  std::vector<std::string> items;
  for (const auto& p : ports) items.push_back(p.name + " (" + p.type + ")");
  return join(items);
}

std::vector<std::string> port_names(const std::vector<PortSpec>& ports) {
  std::vector<std::string> names;
  for (const auto& p : ports) names.push_back(p.name);
  return names;
}

struct NodeEntry {
  std::string name;
  Path path;  ///< {"nodes", name}
  std::string type;
  const NodeType* node_type = nullptr;
};

class SemanticPass {
 public:
  SemanticPass(const Document& doc, Registry& registry, const LoadOptions& options,
               const std::set<std::string>& node_keys, Diagnostics& diags)
      : doc_(doc), registry_(registry), options_(options), node_keys_(node_keys), diags_(diags) {}

  GraphDef run(std::string file) {
    graph_.file = std::move(file);
    if (const json* g = doc_.at({"graph"}); g && g->is_primitive() && !g->is_null()) {
      graph_.name = doc_.marks.at({"graph"}).text;
      if (const std::string why = name_problem(graph_.name); !why.empty() && !graph_.name.empty())
        diags_.error(doc_.mark({"graph"}, false), "bad graph name '" + printable(graph_.name) + "': " + why);
    }
    const json* defaults = doc_.at({"defaults"});
    if (auto q = queue_of(get(defaults, "queue"))) default_queue_ = *q;
    if (auto p = policy_of(get(defaults, "policy"))) default_policy_ = *p;
    collect_nodes();
    parse_overrides();
    for (auto& entry : nodes_)
      if (entry.node_type) build_node(entry);
    check_required_inputs();
    run_static_checks();
    check_cycles();
    build_extensions();
    return std::move(graph_);
  }

 private:
  const NodeEntry* find_entry(const std::string& name) const {
    for (const auto& e : nodes_)
      if (e.name == name) return &e;
    return nullptr;
  }

  // "; plugin <file> not found on the search path: <path>" when plugins are loaded.
  std::string not_found(const std::string& file) const {
    if (!options_.loader) return {};
    return "; plugin " + file + " not found on the search path: " + join(options_.loader->search_path(), ":");
  }

  std::vector<std::string> node_names() const {
    std::vector<std::string> names;
    for (const auto& e : nodes_) names.push_back(e.name);
    return names;
  }

  void collect_nodes() {
    std::vector<std::string> candidates;
    for (const auto& name : doc_.keys({"nodes"})) {
      NodeEntry entry{name, {"nodes", name}, {}, nullptr};
      if (const std::string why = name_problem(entry.name); !why.empty())
        diags_.error(doc_.mark(entry.path), "bad node name '" + printable(entry.name) + "': " + why);
      const Path type_path{"nodes", name, "type"};
      if (const json* type = doc_.at(type_path); type && type->is_string()) {  // else the schema reports it
        const YAML::Mark type_mark = doc_.mark(type_path, false);
        entry.type = type->get<std::string>();
        entry.node_type = registry_.find(entry.type);
        bool failed = false;
        if (!entry.node_type && options_.loader) {
          try {
            if (options_.loader->load_node_type(entry.type, registry_))
              entry.node_type = registry_.find(entry.type);
          } catch (const PluginError& e) {
            diags_.error(type_mark, "node '" + entry.name + "': cannot load node type '" + entry.type +
                                        "': " + e.what());
            failed = true;
          }
        }
        if (!entry.node_type && !failed) {
          if (candidates.empty()) {
            candidates = registry_.names();
            if (options_.loader)
              for (auto& n : options_.loader->available_node_types()) candidates.push_back(std::move(n));
          }
          diags_.error(type_mark, "node '" + entry.name + "': unknown node type '" + entry.type + "'" +
                                      did_you_mean(entry.type, candidates) +
                                      not_found("rgbdflow_node_" + entry.type + ".so"));
        }
      }
      nodes_.push_back(std::move(entry));
    }
  }

  void parse_overrides() {
    for (const auto& text : options_.overrides) {
      SourceLoc loc{"--set " + text, 0, 0};
      const auto eq = text.find('=');
      const auto dot = text.find('.');
      if (eq == std::string::npos || dot == std::string::npos || dot > eq || dot == 0 || dot + 1 == eq) {
        diags_.error(loc, "bad override '" + text + "': expected node.param=value");
        continue;
      }
      const std::string node = text.substr(0, dot);
      Override o{text.substr(dot + 1, eq - dot - 1), {}, loc};
      try {
        Diagnostics scratch(loc.file);  // a value the parameter check refuses anyway
        o.value = to_json(YAML::Load(text.substr(eq + 1)), scratch);
      } catch (const YAML::Exception& e) {
        diags_.error(loc, "bad override value '" + text.substr(eq + 1) + "': " + e.msg);
        continue;
      } catch (const GraphError& e) {  // past the alias limits
        diags_.error(loc, "bad override value: " + e.diagnostics().front().message);
        continue;
      }
      if (!find_entry(node)) {
        diags_.error(loc, "override of unknown node '" + node + "'" + did_you_mean(node, node_names()));
        continue;
      }
      overrides_[node].push_back(std::move(o));
    }
  }

  void build_node(const NodeEntry& entry) {
    const NodeSpec& spec = entry.node_type->spec;
    NodeDef def;
    def.name = entry.name;
    def.type = entry.type;
    def.loc = diags_.loc(doc_.mark(entry.path));
    const std::size_t errors_before = diags_.list().size();
    ParamPlaces places;
    auto ov = overrides_.find(entry.name);
    def.params = bind_params(spec, entry.name, entry.type, doc_.mark(entry.path), doc_,
                             {"nodes", entry.name, "params"}, ov == overrides_.end() ? nullptr : &ov->second,
                             diags_, places);
    // The node type's own static checks run at the end (they see the connected inputs),
    // on values that passed every check above.
    if (diags_.list().size() == errors_before) pending_checks_.push_back({&entry, std::move(places)});

    for (const auto& k : doc_.keys(entry.path)) {
      const Path path{"nodes", entry.name, k};
      const json& v = *doc_.at(path);
      if (k == "parallel") {
        const auto n = v.is_number_integer() ? std::optional(v.get<std::int64_t>()) : std::nullopt;
        if (!n || *n < 1 || *n > 256) continue;
        if (*n > 1 && !spec.is_stateless()) {
          diags_.error(doc_.mark(path, false),
                       "node '" + entry.name + "' (type " + entry.type + ") cannot run 'parallel: " +
                           std::to_string(*n) + "': only stateless node types may run as parallel instances");
        } else {
          def.parallel = static_cast<int>(*n);
        }
      } else if (k == "align") {
        if (auto a = align_of(v.is_object() ? get(&v, "by") : &v)) def.align = *a;
        if (const json* t = get(&v, "tolerance_ms"); t && t->is_number() && t->get<double>() >= 0)
          def.align_tolerance_s = t->get<double>() * 1e-3;
      } else if (k == "inputs") {
        for (const auto& port : doc_.keys(path)) build_edge(entry, {"nodes", entry.name, k, port});
      } else if (!node_keys_.count(k)) {
        if (const ExtensionType* ext = registry_.extension_owning(k))  // else the schema reports it
          add_section(ext->name, doc_.mark(path),
                      {entry.name, entry.type, &spec, k, to_config(doc_, path, diags_)});
      }
    }
    graph_.nodes.push_back(std::move(def));
  }

  void build_edge(const NodeEntry& entry, const Path& path) {
    const NodeSpec& spec = entry.node_type->spec;
    const std::string& port = path.back();
    const std::string who = "node '" + entry.name + "' input '" + port + "'";
    const PortSpec* in = spec.find_input(port);
    if (!in) {
      // The input the user probably meant counts as connected: one typo, one error.
      const std::string meant = closest_match(port, port_names(spec.inputs()));
      if (!meant.empty()) connected_[entry.name].insert(meant);
      std::string msg = "node '" + entry.name + "' (type " + entry.type + ") has no input '" + port + "'" +
                        did_you_mean(port, port_names(spec.inputs()));
      msg += spec.inputs().empty() ? "; it has no inputs" : "; inputs: " + port_list(spec.inputs());
      diags_.error(doc_.mark(path), msg);
      return;
    }
    connected_[entry.name].insert(port);  // even if broken: no second "not connected" error
    EdgeDef edge;
    edge.to_node = entry.name;
    edge.to_port = port;
    const json* value = doc_.at(path);
    edge.queue = queue_of(get(value, "queue")).value_or(default_queue_);
    edge.policy = policy_of(get(value, "policy")).value_or(default_policy_);
    Path from = path;
    if (value->is_object()) from.push_back("from");
    const json* ref_value = doc_.at(from);
    if (!ref_value || !ref_value->is_string()) return;  // the schema reports it
    const std::string ref = ref_value->get<std::string>();
    const YAML::Mark m = doc_.mark(from, false);
    edge.loc = diags_.loc(m);
    const auto dot = ref.find('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == ref.size()) {
      diags_.error(m, who + ": bad reference '" + ref + "': expected 'node.port'");
      return;
    }
    edge.from_node = ref.substr(0, dot);
    edge.from_port = ref.substr(dot + 1);
    const NodeEntry* src = find_entry(edge.from_node);
    if (!src) {
      diags_.error(
          m, who + ": no node named '" + edge.from_node + "'" + did_you_mean(edge.from_node, node_names()));
      return;
    }
    if (!src->node_type) return;  // its type is unknown: reported there
    const NodeSpec& src_spec = src->node_type->spec;
    const PortSpec* out = src_spec.find_output(edge.from_port);
    // Column of the port part inside the reference (quoted scalars start one later).
    const int port_col = static_cast<int>(dot + 1) + (doc_.marks.at(from).quoted ? 1 : 0);
    if (!out) {
      std::string msg = who + ": node '" + edge.from_node + "' (type " + src->type + ") has no output '" +
                        edge.from_port + "'" + did_you_mean(edge.from_port, port_names(src_spec.outputs()));
      msg +=
          src_spec.outputs().empty() ? "; it has no outputs" : "; outputs: " + port_list(src_spec.outputs());
      diags_.error(m, msg, port_col);
      return;
    }
    if (out->type != in->type) {
      diags_.error(m, who + " expects " + in->type + ", '" + ref + "' gives " + out->type);
      return;
    }
    graph_.edges.push_back(std::move(edge));
  }

  void check_required_inputs() {
    for (const auto& entry : nodes_) {
      if (!entry.node_type) continue;
      const Path inputs{"nodes", entry.name, "inputs"};
      const YAML::Mark where = doc_.mark(doc_.at(inputs) ? inputs : entry.path);
      const auto& connected = connected_[entry.name];
      for (const auto& in : entry.node_type->spec.inputs()) {
        if (in.optional || connected.count(in.name)) continue;
        diags_.error(where, "node '" + entry.name + "' (type " + entry.type + ") input '" + in.name +
                                "' is not connected: expected an output of type " + in.type + " (inputs: { " +
                                in.name + ": node.port })");
      }
    }
  }

  // NodeSpec::check() of every node whose parameters are valid, on the NodeConfig it
  // would be constructed from; each problem at the parameter's place.
  void run_static_checks() {
    for (const auto& [entry, places] : pending_checks_) {
      const NodeDef* def = graph_.find_node(entry->name);
      NodeConfig c;
      c.name = def->name;
      c.type = def->type;
      c.params = def->params;
      for (const auto& e : graph_.edges)
        if (e.to_node == def->name) c.connected_inputs.push_back(e.to_port);
      const std::string who = "node '" + entry->name + "'";
      const ParamErrors found = entry->node_type->spec.check_params(c);
      for (const auto& e : found.list()) {
        auto at = places.find(e.param);
        if (at == places.end()) {  // a default (or no parameter): at the node
          const std::string what = e.param.empty() ? "" : " parameter '" + e.param + "' (its default)";
          diags_.error(doc_.mark(entry->path), who + what + ": " + e.message);
        } else {
          diags_.error(at->second.first,
                       who + " parameter '" + e.param + "': " + e.message + at->second.second);
        }
      }
    }
  }

  void check_cycles() {
    std::map<std::string, std::size_t> index;
    for (std::size_t i = 0; i < graph_.nodes.size(); ++i) index[graph_.nodes[i].name] = i;
    std::vector<std::vector<const EdgeDef*>> out(graph_.nodes.size());
    for (const auto& e : graph_.edges) {
      auto f = index.find(e.from_node);
      if (f != index.end() && index.count(e.to_node)) out[f->second].push_back(&e);
    }
    enum Color { kWhite, kGray, kBlack };
    std::vector<Color> color(graph_.nodes.size(), kWhite);
    std::vector<std::size_t> stack;
    std::function<void(std::size_t)> visit = [&](std::size_t u) {
      color[u] = kGray;
      stack.push_back(u);
      for (const EdgeDef* e : out[u]) {
        const std::size_t v = index[e->to_node];
        if (color[v] == kGray) {
          std::string path;
          for (auto it = std::find(stack.begin(), stack.end(), v); it != stack.end(); ++it)
            path += graph_.nodes[*it].name + " -> ";
          diags_.error(e->loc, "cycle in the graph: " + path + graph_.nodes[v].name + " (edge " +
                                   e->from_node + "." + e->from_port + " -> " + e->to_node + "." +
                                   e->to_port + " closes it)");
        } else if (color[v] == kWhite) {
          visit(v);
        }
      }
      stack.pop_back();
      color[u] = kBlack;
    };
    for (std::size_t i = 0; i < graph_.nodes.size(); ++i)
      if (color[i] == kWhite) visit(i);
  }

  // An owned node key: the section goes to its extension, which the graph then uses
  // (declared under `extensions:` or not).
  void add_section(const std::string& ext, const YAML::Mark& m, NodeSection section) {
    auto [it, added] = implicit_.try_emplace(ext);
    if (added) it->second.loc = diags_.loc(m);
    it->second.sections.push_back(std::move(section));
  }

  void build_extensions() {
    std::map<std::string, ExtensionContext> used;
    for (const auto& name : doc_.keys({"extensions"})) {
      ExtensionContext& ctx = used[name];
      ctx.loc = diags_.loc(doc_.mark({"extensions", name}));
      for (const auto& option : doc_.keys({"extensions", name})) {
        const Path path{"extensions", name, option};
        if (const json* v = doc_.at(path); !v->is_primitive() || v->is_null())
          continue;  // the schema reports it
        ctx.options[option] = doc_.marks.at(path).text;
        ctx.option_locs[option] = diags_.loc(doc_.mark(path, false));
      }
    }
    for (auto& [name, ctx] : implicit_) {
      auto [it, added] = used.try_emplace(name, std::move(ctx));
      if (!added) it->second.sections = std::move(ctx.sections);
    }
    for (auto& [name, ctx] : used) {
      if (!registry_.find_extension(name) && options_.loader) {
        try {
          options_.loader->load_extension(name, registry_);
        } catch (const PluginError& e) {
          diags_.error(ctx.loc, "cannot load extension '" + name + "': " + e.what());
          continue;
        }
      }
      if (!registry_.find_extension(name)) {
        diags_.error(ctx.loc, "unknown extension '" + name + "'" +
                                  did_you_mean(name, registry_.extension_names()) +
                                  not_found("rgbdflow_ext_" + name + ".so"));
        continue;
      }
      ctx.graph_name = graph_.name;
      ctx.graph_file = graph_.file;
      graph_.extensions[name] = std::move(ctx);
    }
  }

  const Document& doc_;
  Registry& registry_;
  const LoadOptions& options_;
  const std::set<std::string>& node_keys_;
  Diagnostics& diags_;
  GraphDef graph_;
  std::vector<NodeEntry> nodes_;
  std::map<std::string, std::vector<Override>> overrides_;
  std::map<std::string, std::set<std::string>> connected_;
  std::vector<std::pair<const NodeEntry*, ParamPlaces>> pending_checks_;
  std::map<std::string, ExtensionContext> implicit_;  // owned keys, by extension
  std::size_t default_queue_ = kDefaultQueue;
  QueuePolicy default_policy_ = QueuePolicy::kBlock;
};

}  // namespace

GraphDef check_semantics(const Document& doc, Registry& registry, const LoadOptions& options,
                         const std::set<std::string>& node_keys, Diagnostics& diags,
                         const std::string& file) {
  return SemanticPass(doc, registry, options, node_keys, diags).run(file);
}

}  // namespace rgbdflow::detail
