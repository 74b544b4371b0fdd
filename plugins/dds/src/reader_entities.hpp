// A DataReader on one topic with its subscriber and topic (internal).
#pragma once

#include <string>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include "rgbdflow/dds/dds.hpp"
#include "types.hpp"

namespace rgbdflow::dds {

struct ReaderEntities {
  eprosima::fastdds::dds::DomainParticipant* participant = nullptr;
  eprosima::fastdds::dds::Topic* topic = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber = nullptr;
  eprosima::fastdds::dds::DataReader* reader = nullptr;

  /// Registers the type if needed and creates the reader; throws std::runtime_error.
  /// `direct` (optional): read samples of this direct type (same name and CDR as `idl`).
  /// `naming`: names on the wire (DdsOptions::naming) for the rgbdflow topic name.
  void create(eprosima::fastdds::dds::DomainParticipant* p, const std::string& topic_name, const IdlType& idl,
              const ReaderSettings& settings, eprosima::fastdds::dds::DataReaderListener* listener = nullptr,
              const DirectType* direct = nullptr, const std::string& naming = "rgbdflow");
  void destroy();
};

}  // namespace rgbdflow::dds
