// report_writer: keeps the last Report of each name and writes <name>.json and
// <name>.md (atomically, algo/io) in flush(): end of stream, error, Ctrl-C. Sink, one instance.
//   report_out: { type: report_writer, inputs: { report: besl.report }, params: { dir: reports } }
#include <map>
#include <memory>
#include <string>

#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/io/atomic_file.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {

class ReportWriterNode : public Node {
  struct Options {
    std::string dir = ".";
  };

 public:
  static constexpr Input<Report> kReport{"report", "report (name, JSON, Markdown)"};

  static void describe(NodeSpec& s) {
    s.doc("Writes reports as <name>.json and <name>.md; the last report of each name wins.").traits(kSink);
    s.input(kReport);
    s.param(&Options::dir, "dir", "output directory (relative: against the run's output directory)");
  }

  explicit ReportWriterNode(const NodeConfig& c) : dir_(c.output_path(c.params.bind<Options>().dir)) {}

  void process(Context& ctx) override {
    const auto r = ctx.get(kReport);
    last_[r->name.empty() ? "report" : r->name] = r;
  }

  void flush(Context& /*ctx*/) override {
    // Every file is attempted; every failure is reported (each write is atomic).
    std::string errors;
    for (const auto& [name, r] : last_) {
      write(dir_ + "/" + name + ".json", r->json, errors);
      write(dir_ + "/" + name + ".md", r->markdown, errors);
    }
    if (!errors.empty()) throw DataError(errors);
  }

 private:
  static void write(const std::string& path, const std::string& text, std::string& errors) {
    const bool newline = !text.empty() && text.back() != '\n';
    const io::IoResult r = io::write_file_atomic(path, [&](std::ostream& out) {
      out << text;
      if (newline) out << '\n';
    });
    if (!r) errors += (errors.empty() ? "" : "; ") + r.error;
  }

  std::string dir_;
  std::map<std::string, std::shared_ptr<const Report>> last_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::ReportWriterNode, "report_writer")
