#include "server/service/dds_participant.h"

#include <dirent.h>
#include <unistd.h>

#include <cctype>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <set>
#include <memory>
#include <stdexcept>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

namespace langground::service {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;

namespace {

fdds::DomainParticipantQos loopback_qos(const TransportOptions& o) {
  fdds::DomainParticipantQos qos = fdds::PARTICIPANT_QOS_DEFAULT;
  qos.name(o.participant_name);
  qos.transport().use_builtin_transports = false;

  // Shared memory carries all data between processes of this host; the segment must hold every
  // sample in flight, and a message must hold a whole frame (no fragmentation).
  auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
  shm->segment_size(static_cast<uint32_t>(o.shm_segment_bytes));
  shm->maxMessageSize = static_cast<uint32_t>(std::min<size_t>(o.shm_segment_bytes, 4u << 20));
  qos.transport().user_transports.push_back(shm);

  // UDP restricted to the loopback interface: discovery, and a fallback for data.
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.push_back("127.0.0.1");
  udp->sendBufferSize = udp->receiveBufferSize = 4u << 20;
  udp->maxInitialPeersRange = 16;  // default 4: a 5th participant in a domain would not be found
  qos.transport().user_transports.push_back(udp);

  // Only explicit initial peers: PDP goes to 127.0.0.1 and never to the multicast group. The
  // other locator lists stay default so that SHM locators are announced too.
  Locator_t lo;
  IPLocator::setIPv4(lo, 127, 0, 0, 1);
  qos.wire_protocol().builtin.initialPeersList.push_back(lo);

  // Discovery fast enough for tests and short-lived tools; a vanished peer is noticed in 6 s.
  auto& dc = qos.wire_protocol().builtin.discovery_config;
  dc.leaseDuration = eprosima::fastrtps::Duration_t(6, 0);
  dc.leaseDuration_announcementperiod = eprosima::fastrtps::Duration_t(1, 0);
  dc.initial_announcements.count = 8;
  dc.initial_announcements.period = eprosima::fastrtps::Duration_t(0, 50000000u);
  return qos;
}

}  // namespace

fdds::DomainParticipant* create_participant(const TransportOptions& o) {
  if (o.domain < 0 || o.domain > 232)
    throw std::runtime_error("DDS domain " + std::to_string(o.domain) + " is outside [0, 232]");
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipant* p = nullptr;
  if (o.profile_file.empty()) {
    // Loopback-only mode must not be turned into a discovery-server client by the environment.
    unsetenv("ROS_DISCOVERY_SERVER");
    p = factory->create_participant(o.domain, loopback_qos(o));
    if (!p)
      throw std::runtime_error("cannot create a loopback DDS participant on domain " +
                               std::to_string(o.domain));
    return p;
  }
  if (factory->load_XML_profiles_file(o.profile_file) != ReturnCode_t::RETCODE_OK)
    throw std::runtime_error("cannot load the Fast DDS XML profile file '" + o.profile_file + "'");
  if (o.profile_name.empty())
    p = factory->create_participant(o.domain, fdds::PARTICIPANT_QOS_DEFAULT);
  else
    p = factory->create_participant_with_profile(o.domain, o.profile_name);
  if (!p)
    throw std::runtime_error("cannot create a DDS participant on domain " + std::to_string(o.domain) +
                             " from profile '" +
                             (o.profile_name.empty() ? std::string("(default)") : o.profile_name) +
                             "' in '" + o.profile_file + "'");
  return p;
}

namespace {

constexpr const char* kPortPrefix = "/dev/shm/fastrtps_port";

bool is_port_segment(const std::string& t) {
  if (t.rfind(kPortPrefix, 0) != 0) return false;
  for (size_t i = std::strlen(kPortPrefix); i < t.size(); ++i)
    if (!std::isdigit(static_cast<unsigned char>(t[i]))) return false;
  return t.size() > std::strlen(kPortPrefix);
}

// The shared-memory port segments process `pid` has open: the ones it listens on (it holds
// "<port>_el" open) and the ones it has mapped (its own, and its peers' that it writes to).
std::set<std::string> shm_ports_of(const std::string& pid) {
  std::set<std::string> ports;
  const std::string fd_dir = "/proc/" + pid + "/fd";
  if (DIR* d = opendir(fd_dir.c_str())) {
    while (dirent* e = readdir(d)) {
      char target[512];
      const std::string link = fd_dir + "/" + e->d_name;
      const ssize_t n = readlink(link.c_str(), target, sizeof target - 1);
      if (n <= 3) continue;
      std::string t(target, static_cast<size_t>(n));
      if (t.compare(t.size() - 3, 3, "_el") == 0) t.resize(t.size() - 3);
      if (is_port_segment(t)) ports.insert(t);
    }
    closedir(d);
  }
  std::ifstream maps("/proc/" + pid + "/maps");
  std::string line;
  while (std::getline(maps, line)) {
    const size_t at = line.find(kPortPrefix);
    if (at == std::string::npos) continue;
    const std::string t = line.substr(at, line.find(' ', at) - at);
    if (is_port_segment(t)) ports.insert(t);
  }
  return ports;
}

// Port segments some other live process still has open.
std::set<std::string> ports_in_use_elsewhere() {
  std::set<std::string> used;
  const std::string self = std::to_string(getpid());
  DIR* d = opendir("/proc");
  if (!d) return used;
  while (dirent* e = readdir(d)) {
    const std::string pid = e->d_name;
    if (pid.empty() || !std::isdigit(static_cast<unsigned char>(pid[0])) || pid == self) continue;
    const std::set<std::string> theirs = shm_ports_of(pid);
    used.insert(theirs.begin(), theirs.end());
  }
  closedir(d);
  return used;
}

}  // namespace

void delete_participant(fdds::DomainParticipant* p) {
  if (!p) return;
  const std::set<std::string> before = shm_ports_of("self");
  p->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(p);
  // Fast DDS leaves a closed listener's port segment (and its mutex) behind once a peer has
  // written to it. Such a segment is removed here when nobody needs it any more: its listener is
  // gone (no "_el" lock) and no other process has it open. A segment a live peer still has
  // mapped must stay: a later participant that takes over the port (same participant id)
  // reopens the same file, and the peer's cached mapping keeps reaching it; were it unlinked, the
  // newcomer would listen on a fresh file and never hear from that peer.
  if (before.empty()) return;
  const std::set<std::string> in_use = ports_in_use_elsewhere();
  for (const std::string& port : before) {
    if (access((port + "_el").c_str(), F_OK) == 0 || in_use.count(port)) continue;
    unlink(port.c_str());
    const std::string name = port.substr(port.rfind('/') + 1);
    unlink(("/dev/shm/sem." + name + "_mutex").c_str());
  }
}

}  // namespace langground::service
