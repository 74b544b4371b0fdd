// Error types of the runtime.
#include "rgbdflow/graph/error.hpp"

namespace rgbdflow {

std::string SourceLoc::str() const {
  std::string s = file.empty() ? "<graph>" : file;
  if (line > 0) s += ':' + std::to_string(line) + (col > 0 ? ':' + std::to_string(col) : "");
  return s;
}

std::string Diagnostic::str() const { return loc.str() + ": error: " + message; }

namespace {
std::string join_diagnostics(const std::vector<Diagnostic>& diagnostics) {
  std::string out;
  for (const auto& d : diagnostics) {
    if (!out.empty()) out += '\n';
    out += d.str();
  }
  return out.empty() ? "invalid graph" : out;
}

std::string node_error_text(const std::string& node, const std::string& type, std::uint64_t seq, bool has_seq,
                            const std::string& what) {
  return "node '" + node + "' (type " + type + ") failed" +
         (has_seq ? " at message seq " + std::to_string(seq) : "") + ": " + what;
}
}  // namespace

GraphError::GraphError(std::vector<Diagnostic> diagnostics)
    : std::runtime_error(join_diagnostics(diagnostics)), diagnostics_(std::move(diagnostics)) {}

NodeError::NodeError(std::string node, std::string type, std::uint64_t seq, bool has_seq,
                     const std::string& what)
    : std::runtime_error(node_error_text(node, type, seq, has_seq, what)),
      node_(std::move(node)),
      type_(std::move(type)),
      seq_(seq) {}

}  // namespace rgbdflow
