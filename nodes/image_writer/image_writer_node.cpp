// image_writer: writes every Image message as a PNG named by a pattern with the
// message sequence number ("img_%06d.png" -> img_000042.png) and the image name
// ({name}). Written in process(), so nothing is lost on error or Ctrl-C.
//
// Inputs:  image Image  CV_8U/CV_16U, 1/3/4 channels (BGR); CV_32FC1 depth [m] is
//                       stored as 16-bit with depth_scale units per metre
// Outputs: none (sink)
// Params:  pattern     string  img_%06d.png  file pattern relative to the output dir;
//                                            exactly one %d (with flags/width) for seq, {name}
//          depth_scale double  1000          CV_32F images: value * depth_scale -> uint16
// Threading: sink, one instance.
//
//   preview_out:
//     type: image_writer
//     inputs: { image: fuse.preview }
//     params: { pattern: "preview/{name}_%05d.png" }
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <string_view>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/io/atomic_file.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {

class ImageWriterNode : public Node {
 public:
  static constexpr Input<Image> kImage{"image", "image to write"};

  static void describe(NodeSpec& s) {
    s.doc("Writes one PNG per image, named by a pattern with the sequence number.").traits(kSink);
    s.input(kImage);
    s.param("pattern", "img_%06d.png",
            "file pattern: one %d for the sequence number, {name} for the image name");
    s.param("depth_scale", 1000.0, "CV_32F images: metres * depth_scale stored as 16-bit").range(1e-3, 1e6);
    s.check([](const NodeConfig& c, ParamErrors& e) {
      const Params& p = c.params;
      // Exactly one integer conversion, so that snprintf gets what it expects.
      static const std::regex conv("%[-+ 0#]*[0-9]*d");
      const std::string pattern = p.get<std::string>("pattern");
      const std::string no_escapes = std::regex_replace(pattern, std::regex("%%"), "");
      const auto n = std::distance(std::sregex_iterator(no_escapes.begin(), no_escapes.end(), conv),
                                   std::sregex_iterator());
      const auto percents = std::count(no_escapes.begin(), no_escapes.end(), '%');
      if (n != 1 || percents != 1)
        e.error("pattern", "'" + pattern + "' needs exactly one %d conversion (e.g. img_%06d.png)");
    });
  }

  explicit ImageWriterNode(const NodeConfig& c)
      : pattern_(c.params.get<std::string>("pattern")),  // one %d: s.check()
        depth_scale_(c.params.get<double>("depth_scale")),
        config_(c) {}

  void process(Context& ctx) override {
    const auto img = ctx.get(kImage);
    const Header& h = ctx.header_of(kImage);
    std::string pattern = pattern_;
    for (std::size_t p; (p = pattern.find("{name}")) != std::string::npos;)
      pattern.replace(p, 6, img->name.empty() ? "image" : img->name);
    char buf[4096];
    std::snprintf(buf, sizeof(buf), pattern.c_str(), static_cast<long long>(h.seq));  // NOLINT: validated
    const std::string path = config_.output_path(buf);
    cv::Mat out = img->image;
    if (out.empty()) throw DataError("image " + std::to_string(h.seq) + " is empty (" + path + ")");
    if (out.type() == CV_32FC1) out.convertTo(out, CV_16UC1, depth_scale_);
    const int depth = out.depth();
    if ((depth != CV_8U && depth != CV_16U) ||
        (out.channels() != 1 && out.channels() != 3 && out.channels() != 4))
      throw DataError("image " + std::to_string(h.seq) +
                      ": PNG needs 8/16-bit with 1, 3 or 4 channels, got type " + std::to_string(out.type()));
    std::vector<uchar> png;
    if (!cv::imencode(".png", out, png)) throw DataError(path + ": cannot encode PNG");
    const io::IoResult r =
        io::write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
    if (!r) throw DataError(r.error);
    ++written_;
  }

 private:
  std::string pattern_;
  double depth_scale_;
  NodeConfig config_;
  std::size_t written_ = 0;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::ImageWriterNode, "image_writer")
