#include "topic_writer.hpp"

#include "rgbdflow/dds/dds.hpp"

#include <chrono>
#include <cstdio>
#include <ctime>
#include <stdexcept>
#include <typeinfo>

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/publisher/qos/PublisherQos.hpp>
#include <fastdds/dds/topic/qos/TopicQos.hpp>

namespace rgbdflow::dds {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

std::int64_t thread_cpu_ns() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

}  // namespace

TopicWriter::TopicWriter(ParticipantPtr participant, WriterSettings settings)
    : settings_(std::move(settings)), participant_(std::move(participant)) {
  if (settings_.queue == 0) settings_.queue = 1;
  if (settings_.converter != nullptr && settings_.converter->direct)
    direct_ = settings_.converter->direct.get();
  // The name on the wire (ROS 2 naming renames the type; the CDR stays the same).
  const std::string type_name = wire_type_name(settings_.naming, settings_.idl->name);
  type_ = fdds::TypeSupport(direct_ ? direct_->make_pubsub() : settings_.idl->make_pubsub());
  type_->setName(type_name.c_str());
  // A participant registers a type once; a second topic of the same type reuses it.
  // write() serialises with the registered type, so the samples of this writer must be
  // of that class: fall back to the IDL type if another class holds the name already.
  const fdds::TypeSupport registered = participant_->find_type(type_name);
  if (registered.empty()) {
    if (type_.register_type(participant_.get()) != ReturnCode_t::RETCODE_OK)
      throw std::runtime_error("DDS: cannot register type " + type_name);
  } else if (typeid(*registered.get()) != typeid(*type_.get())) {
    if (!direct_) throw std::runtime_error("DDS: type " + type_name + " registered by another class");
    direct_ = nullptr;
    type_ = fdds::TypeSupport(settings_.idl->make_pubsub());
    type_->setName(type_name.c_str());
    if (typeid(*registered.get()) != typeid(*type_.get()))
      throw std::runtime_error("DDS: type " + type_name + " registered by another class");
  }
  topic_ = participant_->create_topic(wire_topic_name(settings_.naming, settings_.topic), type_name,
                                      fdds::TOPIC_QOS_DEFAULT);
  if (topic_ == nullptr) throw std::runtime_error("DDS: cannot create topic '" + settings_.topic + "'");
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  if (publisher_ == nullptr) throw std::runtime_error("DDS: cannot create a publisher");
  fdds::DataWriterQos qos = fdds::DATAWRITER_QOS_DEFAULT;
  qos.reliability().kind =
      settings_.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  qos.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(0, 200000000);  // 200 ms
  qos.durability().kind =
      settings_.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  if (settings_.keep_all) {
    qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    qos.resource_limits().max_samples = std::max(settings_.depth, 1);
    qos.resource_limits().max_samples_per_instance = std::max(settings_.depth, 1);
  } else {
    qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    qos.history().depth = std::max(settings_.depth, 1);
  }
  qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  if (settings_.async) qos.publish_mode().kind = fdds::ASYNCHRONOUS_PUBLISH_MODE;
  writer_ = publisher_->create_datawriter(topic_, qos);
  if (writer_ == nullptr)
    throw std::runtime_error("DDS: cannot create a writer for '" + settings_.topic + "'");
  thread_ = std::thread([this] { run(); });
}

TopicWriter::~TopicWriter() {
  close(false, 0.0);
  if (writer_) publisher_->delete_datawriter(writer_);
  if (publisher_) participant_->delete_publisher(publisher_);
  if (topic_) participant_->delete_topic(topic_);
}

void TopicWriter::push(Item item) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_) return;
    if (queue_.size() >= settings_.queue) {
      queue_.pop_front();
      dropped_.fetch_add(1, std::memory_order_relaxed);
    }
    queue_.push_back(std::move(item));
  }
  cv_.notify_one();
}

void TopicWriter::offer(const Packet& packet) {
  offered_.fetch_add(1, std::memory_order_relaxed);
  push(Item{packet, nullptr});
}

void TopicWriter::offer_sample(std::shared_ptr<void> sample) {
  offered_.fetch_add(1, std::memory_order_relaxed);
  push(Item{Packet(), std::move(sample)});
}

void TopicWriter::write_item(Item& item) {
  std::shared_ptr<void> sample = item.sample;
  try {
    if (!sample) {
      // Direct type: the sample shares the payload's pixels, serialised straight into
      // the DataWriter's buffer by write(). Otherwise one converted IDL sample.
      sample = direct_ ? direct_->to_sample(item.packet, settings_.convert)
                       : settings_.converter->to_idl(item.packet, settings_.convert);
      fill_header(item.packet.header(), header_of(sample.get()));
      // The marker follows the highest seq written: taps of a node whose steps run
      // concurrently may hand packets over out of seq order.
      if (!have_seq_ || item.packet.header().seq >= last_seq_) {
        have_seq_ = true;
        last_seq_ = item.packet.header().seq;
        last_frame_ = item.packet.header().frame_id;
      }
    }
    header_of(sample.get()).publish_ns(realtime_ns());
    bool ok = writer_->write(sample.get());
    // KEEP_ALL + reliable: a full history times out after max_blocking_time; this thread
    // (never the graph) waits for acknowledgements and tries again until close().
    while (!ok && settings_.keep_all && settings_.reliable && !abort_writes_.load())
      ok = writer_->write(sample.get());
    if (ok)
      published_.fetch_add(1, std::memory_order_relaxed);
    else
      errors_.fetch_add(1, std::memory_order_relaxed);
  } catch (const std::exception& e) {
    if (errors_.fetch_add(1, std::memory_order_relaxed) == 0)
      std::fprintf(stderr, "rgbdflow dds: topic '%s': %s (further errors counted only)\n",
                   settings_.topic.c_str(), e.what());
  }
}

void TopicWriter::run() {
  for (;;) {
    Item item;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      busy_ = false;
      if (queue_.empty()) idle_cv_.notify_all();
      cv_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) break;
      item = std::move(queue_.front());
      queue_.pop_front();
      busy_ = true;
    }
    const std::int64_t t0 = thread_cpu_ns();
    write_item(item);
    thread_cpu_ns_.fetch_add(thread_cpu_ns() - t0, std::memory_order_relaxed);
  }
}

bool TopicWriter::wait_for_subscribers(int n, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (subscribers() < n) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

void TopicWriter::close(bool eos, double drain_timeout_s) {
  if (closed_.exchange(true)) return;
  {
    // Let the writer thread drain the queue, bounded by the timeout.
    std::unique_lock<std::mutex> lock(mutex_);
    idle_cv_.wait_for(lock, std::chrono::duration<double>(drain_timeout_s),
                      [this] { return queue_.empty() && !busy_; });
    if (!queue_.empty()) dropped_.fetch_add(queue_.size(), std::memory_order_relaxed);
    queue_.clear();
    stopping_ = true;
    abort_writes_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
  if (eos && writer_ != nullptr) {
    std::shared_ptr<void> marker = new_marker();
    auto& h = header_of(marker.get());
    h.seq(last_seq_ + 1);
    h.frame_id(last_frame_);
    h.end_of_stream(true);
    h.publish_ns(realtime_ns());
    writer_->write(marker.get());
  }
  if (settings_.reliable && writer_ != nullptr)
    writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
}

std::shared_ptr<void> TopicWriter::new_marker() const {
  return direct_ ? direct_->create() : settings_.idl->create();
}

msgs::MessageHeader& TopicWriter::header_of(void* sample) const {
  return direct_ ? direct_->header(sample) : settings_.idl->header(sample);
}

int TopicWriter::subscribers() const {
  fdds::PublicationMatchedStatus st;
  if (writer_ == nullptr || writer_->get_publication_matched_status(st) != ReturnCode_t::RETCODE_OK) return 0;
  return st.current_count;
}

TopicStats TopicWriter::stats() const {
  TopicStats s;
  s.topic = settings_.topic;
  s.idl_type = settings_.idl->name;
  s.offered = offered_.load();
  s.published = published_.load();
  s.dropped_queue_full = dropped_.load();
  s.errors = errors_.load();
  s.subscribers = subscribers();
  return s;
}

}  // namespace rgbdflow::dds
