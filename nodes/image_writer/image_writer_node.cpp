// image_writer: writes every Image message, and the colour and depth of every RgbdFrame
// ({name} color / depth), as a PNG (algo/io) named by a pattern with the message sequence
// number ("img_%06d.png" -> img_000042.png) and the image name ({name}); CV_32FC1 depth
// [m] is stored as 16-bit. Written in process(), so nothing is lost on error or Ctrl-C.
// Sink, one instance.
//   out: { type: image_writer, inputs: { image: fuse.preview }, params: { pattern: "{name}_%05d.png" } }
#include <string>

#include "rgbdflow/graph/registry.hpp"
#include "rgbdflow/io/image_file.hpp"
#include "rgbdflow/payloads.hpp"

namespace rgbdflow {

class ImageWriterNode : public Node {
  struct Options {
    std::string pattern = "img_%06d.png";
    double depth_scale = 1000;
  };

 public:
  static constexpr Input<Image> kImage{"image", "image to write", true};
  static constexpr Input<RgbdFrame> kFrame{"frame", "frame whose colour and depth to write", true};

  static void describe(NodeSpec& s) {
    s.doc("Writes one PNG per image, named by a pattern with the sequence number.").traits(kSink);
    s.input(kImage).input(kFrame);
    s.param(&Options::pattern, "pattern",
            "file pattern: one %d for the sequence number, {name} for the image name (frames: color, depth)");
    s.param(&Options::depth_scale, "depth_scale", "CV_32F images: metres * depth_scale stored as 16-bit")
        .range(1e-3, 1e6);
    s.check([](const NodeConfig& c, ParamErrors& e) {
      if (const std::string why = io::check_seq_pattern(c.params.bind<Options>().pattern); !why.empty())
        e.error("pattern", why);
    });
  }

  explicit ImageWriterNode(const NodeConfig& c) : o_(c.params.bind<Options>()), config_(c) {}

  void process(Context& ctx) override {
    if (const auto img = ctx.get(kImage)) write(img->image, img->name, ctx.header_of(kImage).seq);
    if (const auto f = ctx.get(kFrame)) {
      write(f->color, "color", ctx.header_of(kFrame).seq);
      write(f->depth, "depth", ctx.header_of(kFrame).seq);
    }
  }

 private:
  void write(const cv::Mat& image, const std::string& name, std::uint64_t seq) const {
    const std::string path = config_.output_path(io::format_seq_pattern(o_.pattern, seq, name));
    if (const io::IoResult r = io::write_png(path, image, o_.depth_scale); !r)
      throw DataError("image " + std::to_string(seq) + ": " + r.error);
  }

  Options o_;
  NodeConfig config_;
};

}  // namespace rgbdflow

RGBDFLOW_NODE(rgbdflow::ImageWriterNode, "image_writer")
