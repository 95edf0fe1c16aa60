// A content filter on a 64-bit id at a fixed place of the sample (client_id or server_id, the
// first two members of Request and Reply). It reads the id straight from the serialized payload;
// the built-in SQL filter would deserialize the whole sample (frame included) for every reader,
// which costs milliseconds per reply. Registered on every langground participant, so the server's
// writer filters on behalf of each client's reader and a reply goes only to its requester.
#pragma once

namespace eprosima::fastdds::dds {
class DomainParticipant;
}

namespace langground::service {

constexpr const char* kIdFilterClass = "LANGGROUND_ID";

// Registers the filter class with the participant (idempotent per participant).
void register_id_filter(eprosima::fastdds::dds::DomainParticipant* participant);

}  // namespace langground::service
