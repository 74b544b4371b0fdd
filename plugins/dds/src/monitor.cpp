// TelemetrySubscriber and TopicEcho: readers whose listeners turn samples into
// records or readable lines (callbacks run on Fast DDS's receive thread).
#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>

#include <fastdds/rtps/writer/WriterDiscoveryInfo.h>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "participant.hpp"
#include "reader_entities.hpp"
#include "rgbdflow/dds/monitor.hpp"
#include "rgbdflow_msgs/TelemetryPubSubTypes.h"
#include "telemetry.hpp"

namespace rgbdflow::dds {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

/// Takes every available sample of a reader and hands it to `fn`; counts the
/// matched writers and notes an end-of-stream marker.
class TakeAllListener : public fdds::DataReaderListener {
 public:
  TakeAllListener(const IdlType& idl, std::function<void(const void*)> fn) : idl_(idl), fn_(std::move(fn)) {}
  void on_data_available(fdds::DataReader* reader) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!sample_) sample_ = idl_.create();
    fdds::SampleInfo info;
    while (reader->take_next_sample(sample_.get(), &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (idl_.header(sample_.get()).end_of_stream()) end_of_stream_ = true;
      fn_(sample_.get());
    }
  }
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& status) override {
    matched_ = status.current_count;
    if (status.current_count > 0) ever_matched_ = true;
  }
  [[nodiscard]] int matched() const { return matched_; }
  [[nodiscard]] bool ever_matched() const { return ever_matched_; }
  [[nodiscard]] bool end_of_stream() const { return end_of_stream_; }

 private:
  std::atomic<int> matched_{0};
  std::atomic<bool> ever_matched_{false};
  std::atomic<bool> end_of_stream_{false};
  const IdlType& idl_;
  std::function<void(const void*)> fn_;
  std::mutex mutex_;
  std::shared_ptr<void> sample_;
};

}  // namespace

struct TelemetrySubscriber::Impl {
  ParticipantPtr participant;
  std::unique_ptr<TakeAllListener> listener;
  ReaderEntities entities;
  ~Impl() { entities.destroy(); }
};

TelemetrySubscriber::TelemetrySubscriber(const DdsOptions& options,
                                         std::function<void(const TelemetryRecord&)> on_record)
    : impl_(std::make_unique<Impl>()) {
  const IdlType* idl = TypeTable::instance().find_idl("rgbdflow::msgs::Telemetry");
  impl_->listener = std::make_unique<TakeAllListener>(*idl, [cb = std::move(on_record)](const void* s) {
    cb(to_record(*static_cast<const msgs::Telemetry*>(s)));
  });
  impl_->participant = make_participant(options, "rgbdflow_monitor");
  ReaderSettings rs;
  rs.reliable = true;
  rs.transient_local = true;  // a monitor started late still gets the graph's last samples
  rs.depth = 32;
  impl_->entities.create(impl_->participant.get(), std::string(kTelemetryTopic), *idl, rs,
                         impl_->listener.get(), nullptr, options.naming);
}

TelemetrySubscriber::~TelemetrySubscriber() = default;

int TelemetrySubscriber::writers() const { return impl_->listener->matched(); }

namespace {

class DiscoveryListener : public fdds::DomainParticipantListener {
 public:
  explicit DiscoveryListener(std::string topic) : topic_(std::move(topic)) {}
  void on_publisher_discovery(fdds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    using Info = eprosima::fastrtps::rtps::WriterDiscoveryInfo;
    if (std::string(info.info.topicName().c_str()) != topic_) return;
    std::lock_guard<std::mutex> lock(mutex);
    if (info.status == Info::REMOVED_WRITER) {
      alive = std::max(0, alive - 1);
      return;
    }
    if (info.status != Info::DISCOVERED_WRITER) return;
    ++alive;
    if (type.empty()) {
      type = info.info.typeName().c_str();
      reliable = info.info.m_qos.m_reliability.kind == fdds::RELIABLE_RELIABILITY_QOS;
      transient_local = info.info.m_qos.m_durability.kind == fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
    }
    cv.notify_all();
  }
  std::mutex mutex;
  std::condition_variable cv;
  std::string type;
  bool reliable = false;
  bool transient_local = false;
  int alive = 0;  ///< writers of the topic discovered and not removed

 private:
  std::string topic_;
};

}  // namespace

struct TopicEcho::Impl {
  std::string topic;
  std::string naming;
  std::function<void(const std::string&)> on_line;
  std::unique_ptr<DiscoveryListener> discovery;
  ParticipantPtr participant;
  std::unique_ptr<TakeAllListener> listener;
  std::atomic<bool> listener_ready{false};  ///< `listener` set (by `thread`)
  ReaderEntities entities;
  std::thread thread;  // creates the reader once the type is known (not inside a callback)
  bool stop = false;
  ~Impl() {
    {
      std::lock_guard<std::mutex> lock(discovery->mutex);
      stop = true;
    }
    discovery->cv.notify_all();
    if (thread.joinable()) thread.join();
    entities.destroy();
    participant.reset();
  }
};

TopicEcho::TopicEcho(const DdsOptions& options, std::string topic,
                     std::function<void(const std::string&)> on_line)
    : impl_(std::make_unique<Impl>()) {
  impl_->topic = std::move(topic);
  impl_->on_line = std::move(on_line);
  impl_->naming = options.naming;
  impl_->discovery = std::make_unique<DiscoveryListener>(wire_topic_name(options.naming, impl_->topic));
  impl_->participant = make_participant(options, "rgbdflow_monitor_echo", impl_->discovery.get());
  Impl* impl = impl_.get();
  impl_->thread = std::thread([impl] {
    std::string type;
    bool reliable = false;
    bool transient_local = false;
    {
      std::unique_lock<std::mutex> lock(impl->discovery->mutex);
      impl->discovery->cv.wait(lock, [impl] { return impl->stop || !impl->discovery->type.empty(); });
      if (impl->stop) return;
      type = impl->discovery->type;
      reliable = impl->discovery->reliable;
      transient_local = impl->discovery->transient_local;
    }
    const IdlType* idl = TypeTable::instance().find_idl(idl_name_of_wire_type(type));
    if (idl == nullptr) {
      impl->on_line("# topic '" + impl->topic + "' has type '" + type + "', unknown to this build");
      return;
    }
    impl->listener =
        std::make_unique<TakeAllListener>(*idl, [impl, idl](const void* s) { impl->on_line(idl->echo(s)); });
    impl->listener_ready = true;
    ReaderSettings rs;
    rs.reliable = reliable;  // mirror the writer: the strongest QoS it offers
    rs.transient_local = transient_local;
    rs.depth = 16;
    try {
      impl->entities.create(impl->participant.get(), impl->topic, *idl, rs, impl->listener.get(), nullptr,
                            impl->naming);
    } catch (const std::exception& e) {
      impl->on_line(std::string("# ") + e.what());
    }
  });
}

TopicEcho::~TopicEcho() = default;

std::string TopicEcho::type_name() const {
  std::lock_guard<std::mutex> lock(impl_->discovery->mutex);
  return impl_->discovery->type;
}

EchoStatus TopicEcho::status() const {
  EchoStatus st;
  {
    std::lock_guard<std::mutex> lock(impl_->discovery->mutex);
    st.type = impl_->discovery->type;
    st.reliable = impl_->discovery->reliable;
    st.transient_local = impl_->discovery->transient_local;
    st.writers_discovered = impl_->discovery->alive;
  }
  if (const TakeAllListener* l = impl_->listener_ready ? impl_->listener.get() : nullptr) {
    st.matched = l->matched();
    st.ever_matched = l->ever_matched();
    st.end_of_stream = l->end_of_stream();
  }
  return st;
}

}  // namespace rgbdflow::dds
