// Wire compatibility of the direct (zero-copy) image types with the fastddsgen types
// of schemas/msgs/Image.idl: identical CDR bytes for every encoding, each side reads
// what the other wrote, malformed payloads are rejected; and across a transport, a
// plain fastddsgen writer read by rgbdflow's PacketReader (direct deserializer), and
// Image topics through the extension and PacketReader.
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <optional>
#include <thread>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/rtps/common/SerializedPayload.h>

#include "dds_test_util.hpp"
#include "direct_types.hpp"
#include "participant.hpp"
#include "rgbdflow/dds/dds.hpp"
#include "rgbdflow/dds/extension.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow_msgs/ImagePubSubTypes.h"
#include "types.hpp"

using namespace rgbdflow;
using eprosima::fastrtps::rtps::SerializedPayload_t;
namespace fdds = eprosima::fastdds::dds;
namespace rdds = rgbdflow::dds;

namespace {

RgbdFrame make_frame(int w, int h, std::uint64_t index) {
  RgbdFrame f;
  f.color = cv::Mat(h, w, CV_8UC3);
  f.depth = cv::Mat(h, w, CV_32FC1);
  cv::randu(f.color, 0, 255);
  cv::randu(f.depth, 0.3, 4.0);
  f.depth.at<float>(0, 0) = 0.0f;
  f.color_camera = {w, h, 500, 501, w / 2.0, h / 2.0};
  f.depth_camera = {w, h, 400, 401, w / 2.0 - 1, h / 2.0};
  f.T_color_depth.translation() = Eigen::Vector3d(0.025, 0, 0);
  f.stamp_s = 1.5 + static_cast<double>(index);
  if (index % 2 == 1)
    f.T_world_camera_gt = Eigen::Isometry3d(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  f.source = index % 3 == 0 ? "" : "synthetic:wire";  // string lengths move later alignment
  f.index = index;
  return f;
}

Header header(std::uint64_t seq, std::string frame_id = "camera") {
  Header h;
  h.seq = seq;
  h.stamp_ns = static_cast<std::int64_t>(seq) * 33'000'000;
  h.frame_id = std::move(frame_id);
  return h;
}

struct Wire {
  std::uint32_t size_provided = 0;
  std::vector<std::uint8_t> bytes;
  std::uint16_t encapsulation = 0;
};

Wire serialize(fdds::TopicDataType& type, void* sample) {
  Wire w;
  w.size_provided = type.getSerializedSizeProvider(sample)();
  SerializedPayload_t payload(w.size_provided);
  EXPECT_TRUE(type.serialize(sample, &payload));
  w.bytes.assign(payload.data, payload.data + payload.length);
  w.encapsulation = payload.encapsulation;
  return w;
}

bool deserialize(fdds::TopicDataType& type, const Wire& w, void* sample) {
  SerializedPayload_t payload(static_cast<std::uint32_t>(w.bytes.size()));
  std::memcpy(payload.data, w.bytes.data(), w.bytes.size());
  payload.length = static_cast<std::uint32_t>(w.bytes.size());
  return type.deserialize(&payload, sample);
}

/// The payload through the generated IDL type and through the direct type.
std::pair<Wire, Wire> both_ways(const Packet& p, const rdds::ConvertOptions& o) {
  const rdds::Converter* c = rdds::TypeTable::instance().find_payload(p.type());
  EXPECT_TRUE(c && c->direct);
  auto idl = c->to_idl(p, o);
  rdds::fill_header(p.header(), c->idl->header(idl.get()));
  auto direct = c->direct->to_sample(p, o);
  rdds::fill_header(p.header(), c->direct->header(direct.get()));
  std::unique_ptr<fdds::TopicDataType> gen(c->idl->make_pubsub());
  std::unique_ptr<fdds::TopicDataType> dir(c->direct->make_pubsub());
  EXPECT_STREQ(gen->getName(), dir->getName());
  EXPECT_EQ(gen->m_typeSize, dir->m_typeSize);
  EXPECT_EQ(gen->m_isGetKeyDefined, dir->m_isGetKeyDefined);
  return {serialize(*gen, idl.get()), serialize(*dir, direct.get())};
}

void expect_same_frame(const RgbdFrame& a, const RgbdFrame& b, bool exact_depth = true) {
  EXPECT_EQ(cv::norm(a.color, b.color, cv::NORM_INF), 0.0);
  if (exact_depth) {
    EXPECT_EQ(cv::norm(a.depth, b.depth, cv::NORM_INF), 0.0);
  }
  EXPECT_EQ(a.depth.type(), b.depth.type());
  EXPECT_EQ(a.color_camera.fx, b.color_camera.fx);
  EXPECT_EQ(a.depth_camera.cx, b.depth_camera.cx);
  EXPECT_TRUE(a.T_color_depth.isApprox(b.T_color_depth));
  EXPECT_EQ(a.T_world_camera_gt.has_value(), b.T_world_camera_gt.has_value());
  EXPECT_EQ(a.stamp_s, b.stamp_s);
  EXPECT_EQ(a.source, b.source);
  EXPECT_EQ(a.index, b.index);
}

}  // namespace

TEST(DdsWire, RgbdImageDirectBytesEqualTheGeneratedType) {
  struct Case {
    const char* what;
    std::string encoding, depth_encoding;
    int w, h;
    bool roi;
  };
  const std::vector<Case> cases = {{"raw 640x480", "raw", "", 640, 480, false},
                                   {"raw odd size", "raw", "", 33, 7, false},
                                   {"raw ROI (non-continuous)", "raw", "", 40, 30, true},
                                   {"16UC1 depth", "raw", "16UC1", 64, 48, false},
                                   {"png", "png", "", 64, 48, false},
                                   {"jpeg + png depth", "jpeg", "", 64, 48, false}};
  std::uint64_t seq = 0;
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    ++seq;
    RgbdFrame f = make_frame(c.roi ? c.w + 9 : c.w, c.roi ? c.h + 5 : c.h, seq);
    if (c.roi) {
      f.color = f.color(cv::Rect(3, 2, c.w, c.h));
      f.depth = f.depth(cv::Rect(3, 2, c.w, c.h));
      ASSERT_FALSE(f.color.isContinuous());
    }
    rdds::ConvertOptions o;
    o.encoding = c.encoding;
    o.depth_encoding = c.depth_encoding;
    const auto [gen, dir] = both_ways(
        make_packet<RgbdFrame>(header(seq, std::string(seq, 'f')), std::make_shared<const RgbdFrame>(f)), o);
    EXPECT_EQ(gen.size_provided, dir.size_provided);
    EXPECT_EQ(gen.encapsulation, dir.encapsulation);
    ASSERT_EQ(gen.bytes.size(), dir.bytes.size());
    EXPECT_TRUE(gen.bytes == dir.bytes);
    EXPECT_EQ(dir.bytes.size(), dir.size_provided);         // the size provider is exact
    if (c.encoding == "raw" && c.depth_encoding.empty()) {  // 7 bytes per pixel on the wire
      EXPECT_GT(dir.bytes.size(), f.color.total() * 7);
    }
  }
}

TEST(DdsWire, EndOfStreamMarkerBytesEqualTheGeneratedType) {
  const rdds::Converter* c = rdds::TypeTable::instance().find_payload("RgbdFrame");
  ASSERT_TRUE(c && c->direct);
  auto idl = c->idl->create();
  auto direct = c->direct->create();
  for (auto* h : {&c->idl->header(idl.get()), &c->direct->header(direct.get())}) {
    h->seq(42);
    h->frame_id("camera");
    h->end_of_stream(true);
  }
  std::unique_ptr<fdds::TopicDataType> gen(c->idl->make_pubsub());
  std::unique_ptr<fdds::TopicDataType> dir(c->direct->make_pubsub());
  const Wire a = serialize(*gen, idl.get());
  const Wire b = serialize(*dir, direct.get());
  EXPECT_TRUE(a.bytes == b.bytes);
  EXPECT_EQ(a.size_provided, b.size_provided);
}

TEST(DdsWire, ImageDirectBytesEqualTheGeneratedType) {
  for (const std::string enc : {"raw", "png", "16UC1"}) {
    SCOPED_TRACE(enc);
    Image im;
    im.image = cv::Mat(37, 51, CV_32FC1);
    cv::randu(im.image, 0.2, 3.0);
    im.name = "depth";
    rdds::ConvertOptions o;
    o.encoding = enc;
    const auto [gen, dir] = both_ways(make_packet<Image>(header(3), std::make_shared<const Image>(im)), o);
    EXPECT_TRUE(gen.bytes == dir.bytes);
    EXPECT_EQ(gen.size_provided, dir.size_provided);
  }
}

TEST(DdsWire, EachSideReadsWhatTheOtherWrote) {
  const rdds::Converter* c = rdds::TypeTable::instance().find_payload("RgbdFrame");
  ASSERT_TRUE(c && c->direct);
  std::unique_ptr<fdds::TopicDataType> gen(c->idl->make_pubsub());
  std::unique_ptr<fdds::TopicDataType> dir(c->direct->make_pubsub());
  const auto in = std::make_shared<const RgbdFrame>(make_frame(160, 120, 5));
  const Packet p = make_packet<RgbdFrame>(header(5), in);
  const rdds::ConvertOptions o;

  // direct writer -> generated (fastddsgen) reader
  auto direct = c->direct->to_sample(p, o);
  rdds::fill_header(p.header(), c->direct->header(direct.get()));
  auto idl_in = c->idl->create();
  ASSERT_TRUE(deserialize(*gen, serialize(*dir, direct.get()), idl_in.get()));
  const Packet a = c->from_idl(idl_in.get());
  EXPECT_EQ(a.header().seq, 5u);
  EXPECT_EQ(a.header().frame_id, "camera");
  expect_same_frame(*a.as<RgbdFrame>(), *in);

  // generated writer -> direct reader (pixels straight into cv::Mat)
  auto idl = c->to_idl(p, o);
  rdds::fill_header(p.header(), c->idl->header(idl.get()));
  auto direct_in = c->direct->create();
  ASSERT_TRUE(deserialize(*dir, serialize(*gen, idl.get()), direct_in.get()));
  const Packet b = c->direct->from_sample(direct_in.get());
  EXPECT_EQ(b.header().stamp_ns, 5 * 33'000'000LL);
  expect_same_frame(*b.as<RgbdFrame>(), *in);
  // the frame owns its pixels: the reused sample no longer refers to them
  EXPECT_TRUE(static_cast<rdds::DirectRgbdImage*>(direct_in.get())->color.pixels.empty());

  // png through the direct reader decodes too
  rdds::ConvertOptions png;
  png.encoding = "png";
  auto idl_png = c->to_idl(p, png);
  ASSERT_TRUE(deserialize(*dir, serialize(*gen, idl_png.get()), direct_in.get()));
  const auto f = c->direct->from_sample(direct_in.get()).as<RgbdFrame>();
  EXPECT_EQ(cv::norm(f->color, in->color, cv::NORM_INF), 0.0);
  EXPECT_LE(cv::norm(f->depth, in->depth, cv::NORM_INF), 0.0005 + 1e-6);
}

TEST(DdsWire, TruncatedOrInconsistentPayloadsAreRejected) {
  const rdds::Converter* c = rdds::TypeTable::instance().find_payload("RgbdFrame");
  std::unique_ptr<fdds::TopicDataType> dir(c->direct->make_pubsub());
  const Packet p =
      make_packet<RgbdFrame>(header(1), std::make_shared<const RgbdFrame>(make_frame(32, 24, 1)));
  auto s = c->direct->to_sample(p, {});
  Wire w = serialize(*dir, s.get());
  auto out = c->direct->create();
  ASSERT_TRUE(deserialize(*dir, w, out.get()));
  Wire cut = w;
  cut.bytes.resize(w.bytes.size() / 2);  // inside the depth data
  EXPECT_FALSE(deserialize(*dir, cut, out.get()));
  // A raw image whose data length disagrees with width x height: read as bytes, and the
  // conversion reports it (as the generated path does).
  auto idl = c->to_idl(p, {});
  static_cast<msgs::RgbdImage*>(idl.get())->color().width(31);
  std::unique_ptr<fdds::TopicDataType> gen(c->idl->make_pubsub());
  ASSERT_TRUE(deserialize(*dir, serialize(*gen, idl.get()), out.get()));
  EXPECT_THROW(c->direct->from_sample(out.get()), std::invalid_argument);
}

TEST(DdsWire, PlainFastddsgenWriterReadByPacketReaderAcrossTheTransport) {
  rdds::DdsOptions o;
  o.domain = rdds::test::unique_domain();
  o.intraprocess = "off";  // through shared memory / UDP
  rdds::ReaderSettings rs;
  rs.reliable = true;
  rs.depth = 16;
  rdds::PacketReader reader(o, "wire/frame", "RgbdFrame", rs);
  auto participant = rdds::make_participant(o, "plain_writer");
  fdds::TypeSupport type(new msgs::RgbdImagePubSubType());  // no rgbdflow code on the write path
  ASSERT_EQ(type.register_type(participant.get()), eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  auto* topic = participant->create_topic("wire/frame", type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  auto* pub = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::DataWriterQos qos = fdds::DATAWRITER_QOS_DEFAULT;
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  qos.history().depth = 8;
  qos.publish_mode().kind = fdds::ASYNCHRONOUS_PUBLISH_MODE;
  auto* w = pub->create_datawriter(topic, qos);
  ASSERT_NE(w, nullptr);
  ASSERT_TRUE(reader.wait_for_writers(1, 10.0));
  fdds::PublicationMatchedStatus st;
  for (int i = 0; i < 1000 && (w->get_publication_matched_status(st), st.current_count) < 1; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const rdds::Converter* c = rdds::TypeTable::instance().find_payload("RgbdFrame");
  std::vector<std::shared_ptr<const RgbdFrame>> sent;
  for (std::uint64_t i = 1; i <= 3; ++i) {
    sent.push_back(std::make_shared<const RgbdFrame>(make_frame(320, 240, i)));
    auto sample = c->to_idl(make_packet<RgbdFrame>(header(i), sent.back()), {});
    rdds::fill_header(header(i), c->idl->header(sample.get()));
    ASSERT_TRUE(w->write(sample.get()));
  }
  std::size_t got = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (got < sent.size() && std::chrono::steady_clock::now() < deadline) {
    if (auto p = reader.take(0.05)) {
      ASSERT_EQ(p->header().seq, got + 1);
      expect_same_frame(*p->as<RgbdFrame>(), *sent[got]);
      ++got;
    }
  }
  EXPECT_EQ(got, sent.size());
  pub->delete_datawriter(w);
  participant->delete_publisher(pub);
  participant->delete_topic(topic);
}

TEST(DdsWire, ImageTopicThroughTheExtensionAndPacketReader) {
  // Image payloads take the direct path on both sides too: raw float depth and png.
  const int domain = rdds::test::unique_domain();
  rdds::DdsOptions o;
  o.domain = domain;
  o.intraprocess = "off";
  rdds::ReaderSettings rs;
  rs.reliable = true;
  rs.depth = 16;
  rdds::PacketReader raw_reader(o, "wire/image_raw", "Image", rs);
  rdds::PacketReader png_reader(o, "wire/image_png", "Image", rs);
  rdds::DdsExtension ext;
  ExtensionContext ctx;
  ctx.options = {{"domain", std::to_string(domain)}, {"intraprocess", "off"}, {"telemetry", "off"}};
  rdds::PublishRequest raw_rq, png_rq;
  raw_rq.node = png_rq.node = "viz";
  raw_rq.port = png_rq.port = "image";
  raw_rq.type = png_rq.type = "Image";
  raw_rq.topic = "wire/image_raw";
  png_rq.topic = "wire/image_png";
  raw_rq.options = {{"reliability", "reliable"}, {"depth", "8"}, {"queue", "8"}};
  png_rq.options = {{"reliability", "reliable"}, {"depth", "8"}, {"queue", "8"}, {"encoding", "png"}};
  ext.configure(ctx, {raw_rq, png_rq});
  ASSERT_TRUE(ext.wait_for_subscribers(1, 10.0));
  ASSERT_TRUE(raw_reader.wait_for_writers(1, 10.0) && png_reader.wait_for_writers(1, 10.0));
  Image im;
  im.image = cv::Mat(48, 64, CV_32FC1);
  cv::randu(im.image, 0.3, 4.0);
  im.name = "depth";
  const auto shared = std::make_shared<const Image>(im);
  ext.tap(raw_rq)->on_packet(make_packet<Image>(header(9), shared));
  ext.tap(png_rq)->on_packet(make_packet<Image>(header(9), shared));
  std::optional<Packet> a, b;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while ((!a || !b) && std::chrono::steady_clock::now() < deadline) {
    if (!a) a = raw_reader.take(0.02);
    if (!b) b = png_reader.take(0.02);
  }
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->header().seq, 9u);
  EXPECT_EQ(a->as<Image>()->name, "depth");
  EXPECT_EQ(cv::norm(a->as<Image>()->image, im.image, cv::NORM_INF), 0.0);
  EXPECT_LE(cv::norm(b->as<Image>()->image, im.image, cv::NORM_INF), 0.0005 + 1e-6);  // png: mm
  ext.on_stop();
}

// Last in this file: intra-process delivery is a process-wide Fast DDS setting.
TEST(DdsWire, DirectWriterToDirectReaderWithIntraProcessDelivery) {
  const int domain = rdds::test::unique_domain();
  rdds::DdsOptions o;
  o.domain = domain;
  o.intraprocess = "full";  // Fast DDS's default: the serialised change is handed over in memory
  rdds::ReaderSettings rs;
  rs.reliable = true;
  rs.depth = 8;
  rdds::PacketReader reader(o, "wire/intra", "RgbdFrame", rs);
  rdds::DdsExtension ext;
  ExtensionContext ctx;
  ctx.options = {{"domain", std::to_string(domain)}, {"intraprocess", "full"}, {"telemetry", "off"}};
  rdds::PublishRequest rq;
  rq.node = "cam";
  rq.port = "frame";
  rq.type = "RgbdFrame";
  rq.topic = "wire/intra";
  rq.options = {{"reliability", "reliable"}, {"depth", "8"}, {"queue", "8"}};
  ext.configure(ctx, {rq});
  ASSERT_TRUE(ext.wait_for_subscribers(1, 10.0));
  ASSERT_TRUE(reader.wait_for_writers(1, 10.0));
  const auto f = std::make_shared<const RgbdFrame>(make_frame(96, 64, 4));
  ext.tap(rq)->on_packet(make_packet<RgbdFrame>(header(4), f));
  std::optional<Packet> p;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!p && std::chrono::steady_clock::now() < deadline) p = reader.take(0.02);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->header().seq, 4u);
  expect_same_frame(*p->as<RgbdFrame>(), *f);
  EXPECT_NE(p->as<RgbdFrame>()->color.data, f->color.data);  // the subscriber owns its copy
  ext.on_stop();
}
