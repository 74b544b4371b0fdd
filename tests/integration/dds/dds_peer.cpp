// Second process of the DDS tests.
//   dds_peer sub <domain> <topic> <payload> <timeout_s> [reliable|best_effort]
//     prints "matched", then "recv seq=S stamp_ns=T info=..." per packet, "eos received=N" at the end.
//   dds_peer raw-pub <domain> <topic> <count>
//     a plain Fast DDS DataWriter of rgbdflow::msgs::Pose (no rgbdflow code on the write path).
//   dds_peer raw-sub <domain> <topic> <timeout_s>
//     a plain Fast DDS DataReader of the fastddsgen rgbdflow::msgs::RgbdImage (no rgbdflow
//     code on the read path): prints "matched", then per sample
//     "recv seq=S index=I color=WxH:ENC:FNV depth=WxH:ENC:FNV source=SRC", "eos received=N".
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "participant.hpp"
#include "rgbdflow/dds/dds.hpp"
#include "rgbdflow/payloads.hpp"
#include "rgbdflow_msgs/ImagePubSubTypes.h"
#include "rgbdflow_msgs/PosePubSubTypes.h"

using namespace rgbdflow;
namespace rdds = rgbdflow::dds;
namespace fdds = eprosima::fastdds::dds;

static int sub(int domain, const std::string& topic, const std::string& payload, double timeout_s,
               bool reliable) {
  rdds::DdsOptions o;
  o.domain = domain;
  rdds::ReaderSettings rs;
  rs.reliable = reliable;
  rs.depth = 64;
  rdds::PacketReader reader(o, topic, payload, rs);
  if (!reader.wait_for_writers(1, timeout_s)) {
    std::printf("timeout waiting for a writer\n");
    return 2;
  }
  std::printf("matched\n");
  std::fflush(stdout);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    auto p = reader.take(0.05);
    if (p) {
      std::string info;
      if (auto f = p->as<RgbdFrame>()) {
        info = "frame " + std::to_string(f->color.cols) + "x" + std::to_string(f->color.rows) +
               " index=" + std::to_string(f->index);
      } else if (auto q = p->as<PoseStamped>()) {
        info = "pose x=" + std::to_string(q->T_world_camera.translation().x());
      }
      std::printf("recv seq=%llu stamp_ns=%lld %s\n", static_cast<unsigned long long>(p->header().seq),
                  static_cast<long long>(p->header().stamp_ns), info.c_str());
      std::fflush(stdout);
    } else if (reader.end_of_stream() || reader.writer_lost()) {
      std::printf("%s received=%llu\n", reader.end_of_stream() ? "eos" : "lost",
                  static_cast<unsigned long long>(reader.received()));
      return 0;
    }
  }
  std::printf("timeout received=%llu\n", static_cast<unsigned long long>(reader.received()));
  return 3;
}

static int raw_pub(int domain, const std::string& topic, int count) {
  rdds::DdsOptions o;
  o.domain = domain;
  auto participant = rdds::make_participant(o, "raw_pub");
  fdds::TypeSupport type(new rgbdflow::msgs::PosePubSubType());
  type.register_type(participant.get());
  auto* t = participant->create_topic(topic, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  auto* pub = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::DataWriterQos qos = fdds::DATAWRITER_QOS_DEFAULT;
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  qos.history().depth = count + 1;
  auto* w = pub->create_datawriter(t, qos);
  fdds::PublicationMatchedStatus st;
  for (int i = 0; i < 1000 && (w->get_publication_matched_status(st), st.current_count) < 1; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  for (int i = 1; i <= count; ++i) {
    rgbdflow::msgs::Pose p;
    p.header().seq(i);
    p.header().stamp_ns(1000LL * i);
    p.T_world_camera().translation({0.5 * i, 0, 0});
    p.T_world_camera().rotation_xyzw({0, 0, 0, 1});
    p.valid(true);
    w->write(&p);
  }
  rgbdflow::msgs::Pose eos;
  eos.header().end_of_stream(true);
  w->write(&eos);
  w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0));
  std::printf("written %d\n", count);
  return 0;
}

/// FNV-1a 64 of the bytes (the tests compute the same over the frame they published).
static unsigned long long fnv1a(const std::vector<std::uint8_t>& v) {
  unsigned long long h = 1469598103934665603ULL;
  for (std::uint8_t b : v) h = (h ^ b) * 1099511628211ULL;
  return h;
}

static std::string image_line(const rgbdflow::msgs::Image& im) {
  return std::to_string(im.width()) + "x" + std::to_string(im.height()) + ":" + im.encoding() + ":" +
         std::to_string(fnv1a(im.data()));
}

static int raw_sub(int domain, const std::string& topic, double timeout_s) {
  rdds::DdsOptions o;
  o.domain = domain;
  auto participant = rdds::make_participant(o, "raw_sub");
  fdds::TypeSupport type(new rgbdflow::msgs::RgbdImagePubSubType());
  type.register_type(participant.get());
  auto* t = participant->create_topic(topic, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  auto* sub = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  fdds::DataReaderQos qos = fdds::DATAREADER_QOS_DEFAULT;
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  qos.history().depth = 64;
  auto* reader = sub->create_datareader(t, qos);
  fdds::SubscriptionMatchedStatus st;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while ((reader->get_subscription_matched_status(st), st.current_count) < 1) {
    if (std::chrono::steady_clock::now() > deadline) {
      std::printf("timeout waiting for a writer\n");
      return 2;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::printf("matched\n");
  std::fflush(stdout);
  rgbdflow::msgs::RgbdImage s;
  fdds::SampleInfo info;
  int received = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 50000000));
    while (reader->take_next_sample(&s, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (s.header().end_of_stream()) {
        std::printf("eos received=%d\n", received);
        return 0;
      }
      ++received;
      std::printf("recv seq=%llu index=%llu color=%s depth=%s source=%s\n",
                  static_cast<unsigned long long>(s.header().seq()),
                  static_cast<unsigned long long>(s.index()), image_line(s.color()).c_str(),
                  image_line(s.depth()).c_str(), s.source().c_str());
      std::fflush(stdout);
    }
  }
  std::printf("timeout received=%d\n", received);
  return 3;
}

int main(int argc, char** argv) {
  const std::string role = argc > 1 ? argv[1] : "";
  if (role == "sub" && argc >= 6)
    return sub(std::atoi(argv[2]), argv[3], argv[4], std::atof(argv[5]),
               argc < 7 || std::string(argv[6]) != "best_effort");
  if (role == "raw-pub" && argc >= 5) return raw_pub(std::atoi(argv[2]), argv[3], std::atoi(argv[4]));
  if (role == "raw-sub" && argc >= 5) return raw_sub(std::atoi(argv[2]), argv[3], std::atof(argv[4]));
  std::fprintf(stderr,
               "usage: dds_peer sub <domain> <topic> <payload> <timeout_s> [reliable|best_effort]\n"
               "       dds_peer raw-pub <domain> <topic> <count>\n"
               "       dds_peer raw-sub <domain> <topic> <timeout_s>\n");
  return 1;
}
