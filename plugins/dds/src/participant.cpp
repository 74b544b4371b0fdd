// Participant factory: the loopback transport (UDPv4 on 127.0.0.1 with initial peer
// 127.0.0.1, plus shared memory) is the default so CI never touches the network.
#include "participant.hpp"

#include <mutex>
#include <stdexcept>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/attributes/LibrarySettingsAttributes.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

namespace rgbdflow::dds {

namespace fdds = eprosima::fastdds::dds;
namespace frtps = eprosima::fastrtps;

namespace {

constexpr std::uint32_t kShmSegmentBytes = 16u * 1024u * 1024u;  ///< fits several 640x480 RGB-D frames
constexpr std::uint32_t kMaxInitialPeers = 32;  ///< participants per host reachable via the unicast peer

std::shared_ptr<eprosima::fastdds::rtps::UDPv4TransportDescriptor> loopback_udp() {
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.emplace_back("127.0.0.1");
  udp->maxInitialPeersRange = kMaxInitialPeers;
  udp->sendBufferSize = 4u * 1024u * 1024u;
  udp->receiveBufferSize = 4u * 1024u * 1024u;
  return udp;
}

void apply_intraprocess(const std::string& mode) {
  if (mode.empty()) return;
  static std::mutex m;
  std::lock_guard<std::mutex> lock(m);
  frtps::LibrarySettingsAttributes s = frtps::xmlparser::XMLProfileManager::library_settings();
  s.intraprocess_delivery = mode == "off"    ? frtps::INTRAPROCESS_OFF
                            : mode == "user" ? frtps::INTRAPROCESS_USER_DATA_ONLY
                                             : frtps::INTRAPROCESS_FULL;
  frtps::xmlparser::XMLProfileManager::library_settings(s);
}

}  // namespace

ParticipantPtr make_participant(const DdsOptions& options, const std::string& name,
                                fdds::DomainParticipantListener* listener) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  apply_intraprocess(options.intraprocess);
  fdds::DomainParticipantQos qos = fdds::PARTICIPANT_QOS_DEFAULT;
  if (!options.profile.empty()) {
    if (factory->load_XML_profiles_file(options.profile) != frtps::types::ReturnCode_t::RETCODE_OK)
      throw std::runtime_error("DDS profile file '" + options.profile + "' could not be loaded");
    if (!options.profile_name.empty()) {
      if (factory->get_participant_qos_from_profile(options.profile_name, qos) !=
          frtps::types::ReturnCode_t::RETCODE_OK)
        throw std::runtime_error("DDS profile file '" + options.profile + "' has no participant profile '" +
                                 options.profile_name + "'");
    } else {
      factory->get_default_participant_qos(qos);
    }
  }
  qos.name(name);
  const std::string& t = options.transport;
  if (t == "loopback" || t == "udp" || t == "shm") {
    qos.transport().use_builtin_transports = false;
    qos.transport().user_transports.clear();
    if (t != "udp") {
      auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
      shm->segment_size(kShmSegmentBytes);
      qos.transport().user_transports.push_back(shm);
    }
    if (t != "shm") {
      qos.transport().user_transports.push_back(loopback_udp());
      frtps::rtps::Locator_t peer;
      peer.kind = LOCATOR_KIND_UDPv4;
      frtps::rtps::IPLocator::setIPv4(peer, 127, 0, 0, 1);
      qos.wire_protocol().builtin.initialPeersList.push_back(peer);
    }
  }
  // Discovery callbacks do not depend on the mask; data callbacks stay with the entities.
  auto mask = fdds::StatusMask::none();
  fdds::DomainParticipant* p = factory->create_participant(options.domain, qos, listener, mask);
  if (p == nullptr)
    throw std::runtime_error("DDS participant on domain " + std::to_string(options.domain) + " (transport " +
                             t + ") could not be created");
  return ParticipantPtr(p, [](fdds::DomainParticipant* q) {
    q->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(q);
  });
}

}  // namespace rgbdflow::dds
