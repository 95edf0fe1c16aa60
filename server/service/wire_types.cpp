#include "server/service/wire_types.h"

#include <fastdds/dds/topic/TypeSupport.hpp>

#include "idl/langgroundPubSubTypes.h"

namespace langground::service {

namespace fdds = eprosima::fastdds::dds;

namespace {

void register_one(fdds::DomainParticipant* p, fdds::TopicDataType* type) {
  fdds::TypeSupport ts(type);
  ts->auto_fill_type_information(false);
  ts->auto_fill_type_object(false);
  ts.register_type(p);
}

template <typename Qos>
void command_common(Qos& q, int depth) {
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = depth;
  q.resource_limits().max_samples = 0;  // 0 = unlimited
  q.resource_limits().max_instances = 0;
  q.resource_limits().max_samples_per_instance = 0;
}

template <typename Qos>
void status_common(Qos& q) {
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 1;
  q.resource_limits().max_samples = 0;
  q.resource_limits().max_instances = 0;
  q.resource_limits().max_samples_per_instance = 0;
}

}  // namespace

void register_wire_types(fdds::DomainParticipant* p) {
  register_one(p, new wire::RequestPubSubType());
  register_one(p, new wire::ReplyPubSubType());
  register_one(p, new wire::ServerStatusPubSubType());
}

fdds::DataWriterQos command_writer_qos(int depth) {
  fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
  command_common(q, depth);
  q.publish_mode().kind = fdds::SYNCHRONOUS_PUBLISH_MODE;
  return q;
}

fdds::DataReaderQos command_reader_qos(int depth) {
  fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
  command_common(q, depth);
  return q;
}

fdds::DataWriterQos status_writer_qos() {
  fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
  status_common(q);
  return q;
}

fdds::DataReaderQos status_reader_qos() {
  fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
  status_common(q);
  return q;
}

}  // namespace langground::service
