// Test harness for one node: constructs it by registered type name through its real
// plugin, sets parameters, pushes messages into named inputs, runs until idle and
// reads named outputs. Used by every node test in the project.
//
//   rgbdflow::Harness h("sift", {{"n_features", 2000}});
//   h.push("frame", frame);                 // any payload type, by value or shared_ptr
//   h.run();                                // processes everything pushed, then flushes
//   auto kps = h.outputs<Keypoints>("keypoints");
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "rgbdflow/graph/node.hpp"
#include "rgbdflow/graph/align.hpp"
#include "rgbdflow/graph/registry.hpp"

namespace rgbdflow {

class Harness {
 public:
  /// Loads the plugin for `type` from the plugin search path. Throws PluginError /
  /// GraphError (bad parameter) like the graph loader would.
  explicit Harness(const std::string& type, const std::map<std::string, ParamValue>& params = {},
                   const std::string& output_dir = ".");
  ~Harness();

  template <class T>
  void push(const std::string& input, T value, Header header = {}) {
    push(input, std::shared_ptr<const T>(std::make_shared<T>(std::move(value))), std::move(header));
  }
  template <class T>
  void push(const std::string& input, std::shared_ptr<const T> value, Header header = {}) {
    push_packet(input, make_packet<T>(std::move(header), std::move(value)));
  }
  void push_packet(const std::string& input, Packet packet);
  /// Marks the end of one input stream (sources of a multi-input node end separately).
  void close(const std::string& input);

  /// Runs the node on everything pushed (aligned like the executor, by seq unless
  /// `align` says otherwise). For a source, runs until it finishes or `max_steps`.
  /// Then calls flush() unless `flush` is false.
  void run(std::size_t max_steps = SIZE_MAX, bool flush = true);
  /// Runs a single process() step on what is queued; false when no step was possible.
  bool step();

  [[nodiscard]] const std::vector<Packet>& packets(const std::string& output) const;
  template <class T>
  [[nodiscard]] std::vector<std::shared_ptr<const T>> outputs(const std::string& output) const {
    std::vector<std::shared_ptr<const T>> out;
    for (const auto& p : packets(output)) out.push_back(p.as<T>());
    return out;
  }
  [[nodiscard]] const std::vector<std::string>& warnings() const;
  [[nodiscard]] const NodeSpec& spec() const;
  [[nodiscard]] bool finished() const;  ///< a source called finish()
  void set_align(AlignBy by, double tolerance_s = 0.0);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rgbdflow
