#include "server/service/id_filter.h"

#include <cstdint>
#include <cstring>
#include <string>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/topic/IContentFilter.hpp>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>

namespace langground::service {

namespace fdds = eprosima::fastdds::dds;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

namespace {

class IdFilter final : public fdds::IContentFilter {
 public:
  IdFilter(size_t offset, uint64_t value) : offset_(offset), value_(value) {}
  void set_value(uint64_t v) { value_ = v; }

  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo&,
                const GUID_t&) const override {
    // 4-byte encapsulation header, then the members; XCDR1 aligns to the data start.
    const size_t at = 4 + offset_;
    if (payload.length < at + 8) return false;
    uint64_t v;
    std::memcpy(&v, payload.data + at, 8);
    const bool little = (payload.data[1] & 1) != 0;  // CDR_LE = 0x0001
    if (!little) v = __builtin_bswap64(v);
    return v == value_;
  }

 private:
  size_t offset_;
  uint64_t value_;
};

bool parse_value(const fdds::IContentFilterFactory::ParameterSeq& params, uint64_t* out) {
  if (params.length() != 1 || params[0] == nullptr) return false;
  try {
    size_t used = 0;
    *out = std::stoull(params[0], &used);
    return used == std::strlen(params[0]);
  } catch (const std::exception&) {
    return false;
  }
}

class IdFilterFactory : public fdds::IContentFilterFactory {
 public:
  ReturnCode create_content_filter(const char*, const char*, const fdds::TopicDataType*,
                                   const char* expression, const ParameterSeq& params,
                                   fdds::IContentFilter*& filter) override {
    uint64_t value = 0;
    if (!parse_value(params, &value)) return ReturnCode::RETCODE_BAD_PARAMETER;
    if (expression == nullptr) {  // parameters update
      if (!filter) return ReturnCode::RETCODE_BAD_PARAMETER;
      static_cast<IdFilter*>(filter)->set_value(value);
      return ReturnCode::RETCODE_OK;
    }
    size_t offset;
    if (std::strcmp(expression, "client_id = %0") == 0)
      offset = 0;
    else if (std::strcmp(expression, "server_id = %0") == 0)
      offset = 8;
    else
      return ReturnCode::RETCODE_BAD_PARAMETER;
    delete static_cast<IdFilter*>(filter);
    filter = new IdFilter(offset, value);
    return ReturnCode::RETCODE_OK;
  }

  ReturnCode delete_content_filter(const char*, fdds::IContentFilter* filter) override {
    delete static_cast<IdFilter*>(filter);
    return ReturnCode::RETCODE_OK;
  }
};

}  // namespace

void register_id_filter(fdds::DomainParticipant* participant) {
  static IdFilterFactory factory;  // outlives every participant
  if (participant->lookup_content_filter_factory(kIdFilterClass) == nullptr)
    participant->register_content_filter_factory(kIdFilterClass, &factory);
}

}  // namespace langground::service
