// PacketReader and the reader entities shared with the monitor.
#include <chrono>
#include <stdexcept>
#include <thread>
#include <typeinfo>

#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/qos/TopicQos.hpp>

#include "participant.hpp"
#include "reader_entities.hpp"

namespace rgbdflow::dds {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

void ReaderEntities::create(fdds::DomainParticipant* p, const std::string& topic_name, const IdlType& idl,
                            const ReaderSettings& settings, fdds::DataReaderListener* listener,
                            const DirectType* direct, const std::string& naming) {
  participant = p;
  const std::string type_name = wire_type_name(naming, idl.name);
  fdds::TypeSupport type(direct ? direct->make_pubsub() : idl.make_pubsub());
  type->setName(type_name.c_str());
  const fdds::TypeSupport registered = p->find_type(type_name);
  if (registered.empty()) {
    if (type.register_type(p) != ReturnCode_t::RETCODE_OK)
      throw std::runtime_error("DDS: cannot register type " + type_name);
  } else if (typeid(*registered.get()) != typeid(*type.get())) {
    // take() deserialises with the registered type: the caller's samples must match it.
    throw std::runtime_error("DDS: type " + type_name +
                             " is registered by another class in this participant");
  }
  topic = p->create_topic(wire_topic_name(naming, topic_name), type_name, fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw std::runtime_error("DDS: cannot create topic '" + topic_name + "'");
  subscriber = p->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (subscriber == nullptr) throw std::runtime_error("DDS: cannot create a subscriber");
  fdds::DataReaderQos qos = fdds::DATAREADER_QOS_DEFAULT;
  qos.reliability().kind =
      settings.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  qos.durability().kind =
      settings.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = std::max(settings.depth, 1);
  qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  reader = subscriber->create_datareader(topic, qos, listener,
                                         listener ? fdds::StatusMask::data_available()
                                                        << fdds::StatusMask::subscription_matched()
                                                  : fdds::StatusMask::none());
  if (reader == nullptr) throw std::runtime_error("DDS: cannot create a reader for '" + topic_name + "'");
}

void ReaderEntities::destroy() {
  if (reader) subscriber->delete_datareader(reader);
  if (subscriber) participant->delete_subscriber(subscriber);
  if (topic) participant->delete_topic(topic);
  reader = nullptr;
  subscriber = nullptr;
  topic = nullptr;
}

struct PacketReader::Impl {
  ParticipantPtr participant;
  ReaderEntities entities;
  const Converter* converter = nullptr;
  const DirectType* direct = nullptr;  ///< the converter's direct type (pixels read into cv::Mat)
  std::shared_ptr<void> sample;
  [[nodiscard]] const msgs::MessageHeader& header() const {
    return direct ? direct->header(sample.get()) : converter->idl->header(sample.get());
  }
  [[nodiscard]] Packet packet() const {
    return direct ? direct->from_sample(sample.get()) : converter->from_idl(sample.get());
  }
  bool eos = false;
  std::uint64_t received = 0;
  std::int64_t last_publish_ns = 0;
};

PacketReader::PacketReader(const DdsOptions& options, const std::string& topic, const std::string& payload,
                           const ReaderSettings& settings)
    : impl_(std::make_unique<Impl>()) {
  if (std::string why = check_topic_name(topic, true); !why.empty())
    throw std::invalid_argument("topic name '" + topic + "' " + why);
  impl_->converter = TypeTable::instance().find_payload(payload);
  if (impl_->converter == nullptr || !impl_->converter->from_idl)
    throw std::invalid_argument("payload type '" + payload + "' cannot be received over DDS");
  impl_->direct = impl_->converter->direct.get();
  impl_->participant = make_participant(options, "rgbdflow_subscribe");
  impl_->entities.create(impl_->participant.get(), topic, *impl_->converter->idl, settings, nullptr,
                         impl_->direct, options.naming);
  impl_->sample = impl_->direct ? impl_->direct->create() : impl_->converter->idl->create();
}

PacketReader::~PacketReader() { impl_->entities.destroy(); }

std::optional<Packet> PacketReader::take(double wait_s) {
  auto* reader = impl_->entities.reader;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
  for (;;) {
    fdds::SampleInfo info;
    while (reader->take_next_sample(impl_->sample.get(), &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const auto& h = impl_->header();
      if (h.end_of_stream()) {
        impl_->eos = true;
        continue;
      }
      ++impl_->received;
      impl_->last_publish_ns = h.publish_ns();
      return impl_->packet();
    }
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline || impl_->eos) return std::nullopt;
    const double left = std::chrono::duration<double>(deadline - now).count();
    const auto sec = static_cast<std::int32_t>(left);
    reader->wait_for_unread_message(
        eprosima::fastrtps::Duration_t(sec, static_cast<std::uint32_t>((left - sec) * 1e9)));
  }
}

bool PacketReader::end_of_stream() const { return impl_->eos; }

int PacketReader::matched() const {
  fdds::SubscriptionMatchedStatus st;
  if (impl_->entities.reader->get_subscription_matched_status(st) != ReturnCode_t::RETCODE_OK) return 0;
  return st.current_count;
}

bool PacketReader::writer_lost() const {
  fdds::SubscriptionMatchedStatus st;
  if (impl_->entities.reader->get_subscription_matched_status(st) != ReturnCode_t::RETCODE_OK) return false;
  return st.total_count > 0 && st.current_count == 0;
}

bool PacketReader::wait_for_writers(int n, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (matched() < n) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

std::uint64_t PacketReader::received() const { return impl_->received; }
std::int64_t PacketReader::last_publish_ns() const { return impl_->last_publish_ns; }

}  // namespace rgbdflow::dds
