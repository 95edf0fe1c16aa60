// Client's scenario commands: one request, one reply each.
#include <functional>

#include "client_sdk/src/client_core.h"
#include "langground/client.h"

namespace langground {

namespace {

wire::Reply scenario_call(detail::ClientCore& core, uint64_t server_id, wire::RequestKind kind,
                          const std::string& what,
                          const std::function<void(wire::ScenarioArgs&)>& fill) {
  const uint64_t server = core.choose_server(server_id);
  wire::Request req;
  req.kind(kind);
  req.scenario().editor_token(core.options().editor_token);
  fill(req.scenario());
  wire::Reply reply;
  core.call(req, reply, server, what);
  return reply;
}

ScenarioInfo first_info(const wire::Reply& r) {
  ScenarioInfo info;
  if (r.scenarios().empty()) return info;
  const wire::ScenarioInfo& s = r.scenarios()[0];
  info.name = s.name();
  info.version = static_cast<int>(s.version());
  info.read_only = s.read_only();
  info.summary = s.summary();
  return info;
}

}  // namespace

std::vector<ScenarioInfo> Client::list_scenarios(uint64_t server_id) {
  const wire::Reply r = scenario_call(*core_, server_id, wire::REQUEST_SCENARIO_LIST,
                                      "the scenario list", [](wire::ScenarioArgs&) {});
  std::vector<ScenarioInfo> out;
  for (const wire::ScenarioInfo& s : r.scenarios())
    out.push_back({s.name(), static_cast<int>(s.version()), s.read_only(), s.summary()});
  return out;
}

std::string Client::get_scenario(const std::string& name, uint64_t server_id) {
  return scenario_call(*core_, server_id, wire::REQUEST_SCENARIO_GET, "scenario '" + name + "'",
                       [&](wire::ScenarioArgs& a) { a.name(name); })
      .scenario_json();
}

ScenarioInfo Client::create_scenario(const std::string& name, const std::string& from,
                                     uint64_t server_id) {
  return first_info(scenario_call(*core_, server_id, wire::REQUEST_SCENARIO_CREATE,
                                  "creating scenario '" + name + "' from '" + from + "'",
                                  [&](wire::ScenarioArgs& a) {
                                    a.name(name);
                                    a.source(from);
                                  }));
}

ScenarioInfo Client::apply_scenario(const std::string& json, uint64_t server_id) {
  return first_info(scenario_call(*core_, server_id, wire::REQUEST_SCENARIO_APPLY,
                                  "applying a scenario document",
                                  [&](wire::ScenarioArgs& a) { a.document(json); }));
}

ScenarioInfo Client::set_scenario(const std::string& name, const std::vector<FieldEdit>& edits,
                                  uint64_t server_id) {
  return first_info(scenario_call(*core_, server_id, wire::REQUEST_SCENARIO_SET,
                                  "setting fields of scenario '" + name + "'",
                                  [&](wire::ScenarioArgs& a) {
                                    a.name(name);
                                    for (const FieldEdit& e : edits) {
                                      wire::FieldEdit w;
                                      w.key(e.key);
                                      w.value(e.value);
                                      a.edits().push_back(std::move(w));
                                    }
                                  }));
}

void Client::delete_scenario(const std::string& name, uint64_t server_id) {
  scenario_call(*core_, server_id, wire::REQUEST_SCENARIO_DELETE,
                "deleting scenario '" + name + "'", [&](wire::ScenarioArgs& a) { a.name(name); });
}

}  // namespace langground
