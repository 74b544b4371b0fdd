// Error types of the runtime. Errors a user can cause name the place (file:line:col,
// node, port, parameter, sequence number) and what was expected.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace rgbdflow {

/// A position in a graph file; line and column are 1-based, 0 when unknown.
struct SourceLoc {
  std::string file;
  int line = 0;
  int col = 0;

  [[nodiscard]] std::string str() const;  ///< "file:line:col"
};

struct Diagnostic {
  SourceLoc loc;
  std::string message;

  [[nodiscard]] std::string str() const;  ///< "file:line:col: error: message"
};

/// The graph description is invalid. Carries every problem found, in file order.
class GraphError : public std::runtime_error {
 public:
  explicit GraphError(std::vector<Diagnostic> diagnostics);
  [[nodiscard]] const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

/// A plugin could not be found or loaded (missing file, wrong ABI, missing symbol).
class PluginError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A node failed while the graph ran. Names the node, its type and the message.
class NodeError : public std::runtime_error {
 public:
  NodeError(std::string node, std::string type, std::uint64_t seq, bool has_seq, const std::string& what);
  [[nodiscard]] const std::string& node() const { return node_; }
  [[nodiscard]] const std::string& type() const { return type_; }
  [[nodiscard]] std::uint64_t seq() const { return seq_; }

 private:
  std::string node_;
  std::string type_;
  std::uint64_t seq_;
};

/// Thrown by nodes for bad data they cannot process (corrupt file, wrong size...).
/// The runtime turns it into a NodeError naming the node and sequence number.
class DataError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace rgbdflow
