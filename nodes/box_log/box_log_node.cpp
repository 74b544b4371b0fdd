// box_log: sink writing every BoxMeasurement event as one CSV row and one JSON record,
// plus the count of each status (ok, no_platform, touching_border, multiple_objects,
// not_a_box, not_stationary) in the JSON summary; (re)written atomically in flush(): at
// the end of the stream, on error and on Ctrl-C. Dimensions are empty unless status is ok.
// Sink, one instance.
//   log: { type: box_log, inputs: { measurement: measure.measurement }, params: { csv: boxes.csv } }
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/io/atomic_file.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {

class BoxLogNode : public Node {
  struct Options {
    std::string csv = "boxes.csv";
    std::string json = "boxes.json";
  };

 public:
  static constexpr Input<BoxMeasurement> kIn{"measurement", "box measurements / statuses"};

  static void describe(NodeSpec& s) {
    s.doc("Writes box measurements and status counts as CSV and JSON (in flush: end, error, Ctrl-C).")
        .traits(kSink);
    s.input(kIn);
    s.param(&Options::csv, "csv", "CSV file; empty: none (relative: against the output directory)");
    s.param(&Options::json, "json", "JSON file; empty: none");
  }

  explicit BoxLogNode(const NodeConfig& c) : name_(c.name) {
    const Options o = c.params.bind<Options>();
    if (!o.csv.empty()) csv_ = c.output_path(o.csv);
    if (!o.json.empty()) json_ = c.output_path(o.json);
  }

  void process(Context& ctx) override { rows_.push_back(*ctx.get(kIn)); }

  void flush(Context& /*ctx*/) override {
    std::map<std::string, int> counts;
    for (const char* s :
         {"ok", "no_platform", "touching_border", "multiple_objects", "not_a_box", "not_stationary"})
      counts[s] = 0;
    for (const auto& r : rows_) ++counts[r.status_name];
    // Both files are attempted; every failure is reported (each write is atomic).
    std::string errors;
    auto note = [&](const io::IoResult& r) {
      if (!r) errors += (errors.empty() ? "" : "; ") + r.error;
    };
    if (!csv_.empty()) note(io::write_file_atomic(csv_, [&](std::ostream& f) { write_csv(f); }));
    if (!json_.empty()) note(io::write_file_atomic(json_, json_text(counts)));
    if (!errors.empty()) throw DataError("box_log '" + name_ + "': " + errors);
  }

 private:
  static std::string num(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3f", v);
    return b;
  }
  static std::string quoted(const std::string& s) {
    std::string out = "\"";
    for (char ch : s) out += ch == '"' ? std::string("\"\"") : std::string(1, ch);
    return out + "\"";
  }

  void write_csv(std::ostream& f) const {
    f << "object,seq,stamp_s,status,length_mm,width_mm,height_mm,sigma_length_mm,sigma_width_mm,"
         "sigma_height_mm,depth_length_mm,depth_width_mm,depth_height_mm,depth_sigma_length_mm,"
         "depth_sigma_width_mm,depth_sigma_height_mm,colour_refined,frames_averaged,detail\n";
    for (const auto& r : rows_) {
      f << r.object_index << ',' << r.seq << ',' << num(r.stamp_s) << ',' << r.status_name;
      for (const Eigen::Vector3d* v :
           {&r.dims_mm, &r.sigma_mm, &r.depth_only_dims_mm, &r.depth_only_sigma_mm})
        for (int i = 0; i < 3; ++i) f << ',' << (r.valid() ? num((*v)[i]) : "");
      f << ',' << (r.valid() ? (r.colour_refined ? "1" : "0") : "") << ',' << r.frames_averaged << ','
        << quoted(r.detail) << '\n';
    }
  }

  [[nodiscard]] std::string json_text(const std::map<std::string, int>& counts) const {
    nlohmann::json j;
    j["counts"] = counts;
    j["events"] = static_cast<int>(rows_.size());
    auto& arr = j["measurements"] = nlohmann::json::array();
    auto vec = [](const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
    for (const auto& r : rows_) {
      nlohmann::json e{{"object", r.object_index}, {"seq", r.seq},
                       {"stamp_s", r.stamp_s},     {"status", r.status_name},
                       {"detail", r.detail},       {"frames_averaged", r.frames_averaged}};
      if (r.valid()) {
        e["dims_mm"] = vec(r.dims_mm);
        e["sigma_mm"] = vec(r.sigma_mm);
        e["depth_only_dims_mm"] = vec(r.depth_only_dims_mm);
        e["depth_only_sigma_mm"] = vec(r.depth_only_sigma_mm);
        e["colour_refined"] = r.colour_refined;
        e["top_rms_mm"] = r.top_rms_mm;
        e["centre_camera_m"] = vec(r.T_camera_box.translation());
      }
      arr.push_back(std::move(e));
    }
    return j.dump(2) + '\n';
  }

  std::string name_, csv_, json_;
  std::vector<BoxMeasurement> rows_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::BoxLogNode, "box_log")
