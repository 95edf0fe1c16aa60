// Creating DomainParticipants the way every langground process does: loopback only by default
// (shared memory + UDP on 127.0.0.1, discovery by unicast to 127.0.0.1, multicast never sent),
// or from a user-supplied Fast DDS XML profile for multi-host set-ups.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace eprosima::fastdds::dds {
class DomainParticipant;
}

namespace langground::service {

struct TransportOptions {
  int domain = 0;                  // DDS domain id, 0..232
  std::string profile_file;        // Fast DDS XML; empty = built-in loopback-only set-up
  std::string profile_name;        // participant profile in profile_file; empty = its default
  size_t shm_segment_bytes = 8u << 20;  // room for the frames a participant has in flight
  std::string participant_name = "langground";
};

// Throws std::runtime_error naming the domain / file / profile when creation fails.
eprosima::fastdds::dds::DomainParticipant* create_participant(const TransportOptions& options);

// Deletes the participant and everything it contains (no-op for null).
void delete_participant(eprosima::fastdds::dds::DomainParticipant* participant);

}  // namespace langground::service
