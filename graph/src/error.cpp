// Error types of the runtime.
#include "rgbdflow/graph/error.hpp"

#include <sstream>

namespace rgbdflow {

std::string SourceLoc::str() const {
  std::ostringstream s;
  s << (file.empty() ? "<graph>" : file);
  if (line > 0) {
    s << ':' << line;
    if (col > 0) s << ':' << col;
  }
  return s.str();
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
  std::ostringstream s;
  s << "node '" << node << "' (type " << type << ") failed";
  if (has_seq) s << " at message seq " << seq;
  s << ": " << what;
  return s.str();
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
