// Fast DDS participant creation with rgbdflow's transport choices (internal).
#pragma once

#include <memory>
#include <string>

#include <fastdds/dds/domain/DomainParticipant.hpp>

#include "rgbdflow/dds/dds.hpp"

namespace rgbdflow::dds {

using ParticipantPtr = std::shared_ptr<eprosima::fastdds::dds::DomainParticipant>;

/// Creates a participant on options.domain with the chosen transport; the deleter
/// deletes every contained entity first. Throws std::runtime_error on failure.
/// `listener` (optional) receives discovery callbacks for the participant's life.
ParticipantPtr make_participant(const DdsOptions& options, const std::string& name,
                                eprosima::fastdds::dds::DomainParticipantListener* listener = nullptr);

}  // namespace rgbdflow::dds
