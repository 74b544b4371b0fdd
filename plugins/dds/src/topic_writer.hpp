// One published topic (internal): a bounded queue filled by the graph's taps and a
// writer thread that converts and writes. The graph never waits on DDS: when the
// queue is full the oldest queued packet is dropped and counted.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include "participant.hpp"
#include "rgbdflow/dds/extension.hpp"
#include "types.hpp"

namespace rgbdflow::dds {

struct WriterSettings {
  std::string topic;
  const IdlType* idl = nullptr;
  const Converter* converter = nullptr;  ///< null: only offer_sample() (pre-converted)
  ConvertOptions convert;
  bool reliable = false;
  int depth = 1;          ///< KEEP_LAST depth
  bool keep_all = false;  ///< KEEP_ALL history (reliable: the writer thread may wait)
  bool transient_local = false;
  bool async = false;               ///< ASYNCHRONOUS_PUBLISH_MODE (fragmented large samples)
  std::size_t queue = 4;            ///< bounded queue between taps and the writer thread
  std::string naming = "rgbdflow";  ///< names on the wire (DdsOptions::naming)
};

class TopicWriter {
 public:
  /// Creates topic, publisher and DataWriter on `participant` (kept alive as long as
  /// this writer); throws std::runtime_error.
  TopicWriter(ParticipantPtr participant, WriterSettings settings);
  ~TopicWriter();
  TopicWriter(const TopicWriter&) = delete;
  TopicWriter& operator=(const TopicWriter&) = delete;

  /// Never waits for DDS: queues the shared packet; a full queue drops its oldest.
  void offer(const Packet& packet);
  /// Same for an already converted IDL sample (telemetry).
  void offer_sample(std::shared_ptr<void> sample);
  bool wait_for_subscribers(int n, double timeout_s);
  /// Writes what is queued (up to `drain_timeout_s`), then the end-of-stream marker
  /// (`eos`), waits for acknowledgements of reliable readers and stops the thread.
  void close(bool eos, double drain_timeout_s);
  [[nodiscard]] TopicStats stats() const;
  [[nodiscard]] int subscribers() const;
  /// CPU time of the writer thread [s] (telemetry cost measurement).
  [[nodiscard]] double thread_cpu_s() const { return thread_cpu_ns_.load() * 1e-9; }

 private:
  struct Item {
    Packet packet;
    std::shared_ptr<void> sample;
  };
  void run();
  void write_item(Item& item);
  [[nodiscard]] std::shared_ptr<void> new_marker() const;
  [[nodiscard]] msgs::MessageHeader& header_of(void* sample) const;
  void push(Item item);

  WriterSettings settings_;
  ParticipantPtr participant_;
  /// The converter's direct type (zero-copy samples) when it has one, else null: every
  /// packet sample and the end-of-stream marker are then of that type.
  const DirectType* direct_ = nullptr;
  eprosima::fastdds::dds::TypeSupport type_;
  eprosima::fastdds::dds::Topic* topic_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;

  mutable std::mutex mutex_;
  std::condition_variable cv_;       ///< work for the writer thread
  std::condition_variable idle_cv_;  ///< the writer thread went idle (close)
  std::deque<Item> queue_;
  bool stopping_ = false;
  bool busy_ = false;
  std::thread thread_;
  std::uint64_t last_seq_ = 0;  ///< highest seq written (the end-of-stream marker is +1)
  bool have_seq_ = false;
  std::string last_frame_;
  std::atomic<std::uint64_t> offered_{0}, published_{0}, dropped_{0}, errors_{0};
  std::atomic<std::int64_t> thread_cpu_ns_{0};
  std::atomic<bool> closed_{false};
  std::atomic<bool> abort_writes_{false};  ///< close(): stop retrying a full KEEP_ALL history
};

}  // namespace rgbdflow::dds
