// Registration of the wire types with a participant, and the QoS every langground endpoint uses.
#pragma once

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

namespace langground::service {

// Registers Request, Reply and ServerStatus. Type information is not announced (other vendors'
// DDS, e.g. Cyclone 0.10, reject endpoints that announce it).
void register_wire_types(eprosima::fastdds::dds::DomainParticipant* participant);

// Reliable, volatile, KEEP_LAST `depth` per instance, no limit on instances (keys are client ids).
eprosima::fastdds::dds::DataWriterQos command_writer_qos(int depth);
eprosima::fastdds::dds::DataReaderQos command_reader_qos(int depth);
// Reliable, transient-local, last sample per server, so late joiners see every server at once.
eprosima::fastdds::dds::DataWriterQos status_writer_qos();
eprosima::fastdds::dds::DataReaderQos status_reader_qos();

}  // namespace langground::service
