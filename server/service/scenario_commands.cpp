#include "server/service/scenario_commands.h"

#include <stdexcept>

#include "idl/langground.h"

namespace langground::service {

namespace {

struct PermissionDenied : std::runtime_error {
  using std::runtime_error::runtime_error;
};

void put_info(wire::Reply& r, const sim::Scenario& s) {
  wire::ScenarioInfo info;
  info.name(s.name);
  info.version(static_cast<uint32_t>(s.version));
  info.read_only(s.name == sim::ScenarioStore::kBuiltinName);
  r.scenarios().push_back(std::move(info));
}

std::string join(const std::vector<std::string>& parts) {
  std::string all;
  for (const std::string& p : parts) all += (all.empty() ? "" : "; ") + p;
  return all;
}

const char* command_name(wire::RequestKind k) {
  switch (k) {
    case wire::REQUEST_SCENARIO_LIST: return "scenario list";
    case wire::REQUEST_SCENARIO_GET: return "scenario show";
    case wire::REQUEST_SCENARIO_CREATE: return "scenario create";
    case wire::REQUEST_SCENARIO_APPLY: return "scenario apply";
    case wire::REQUEST_SCENARIO_SET: return "scenario set";
    case wire::REQUEST_SCENARIO_DELETE: return "scenario delete";
    default: return "scenario command";
  }
}

}  // namespace

ScenarioCommands::ScenarioCommands(sim::ScenarioStore& store, ScenarioArt& art, EditPolicy policy,
                                   std::string server_name)
    : store_(store), art_(art), policy_(std::move(policy)), server_name_(std::move(server_name)) {}

void ScenarioCommands::handle(const wire::Request& req, wire::Reply& r) {
  r.scenarios().clear();
  r.scenario_json().clear();
  auto fail = [&](wire::ErrorCode code, const std::string& what) {
    r.scenarios().clear();
    r.scenario_json().clear();
    r.error(code);
    r.message() = std::string(command_name(req.kind())) + ": " + what;
  };
  try {
    run(req, r);
  } catch (const PermissionDenied& e) {
    fail(wire::ERROR_PERMISSION_DENIED, e.what());
  } catch (const sim::ScenarioNotFound& e) {
    fail(wire::ERROR_SCENARIO_NOT_FOUND, e.what());
  } catch (const sim::ScenarioExists& e) {
    fail(wire::ERROR_SCENARIO_EXISTS, e.what());
  } catch (const sim::ScenarioReadOnly& e) {
    fail(wire::ERROR_SCENARIO_READ_ONLY, e.what());
  } catch (const std::invalid_argument& e) {
    fail(wire::ERROR_SCENARIO_INVALID, std::string(e.what()) + " (nothing was changed)");
  } catch (const std::exception& e) {
    fail(wire::ERROR_INTERNAL, e.what());
  }
}

void ScenarioCommands::check_can_edit(const wire::Request& req) const {
  if (policy_.allow_edit) return;
  const std::string& token = req.scenario().editor_token();
  if (!policy_.editor_token.empty()) {
    if (token == policy_.editor_token) return;
    throw PermissionDenied(std::string("server '") + server_name_ + "' accepts scenario edits only with its editor token (" +
                           (token.empty() ? "none was given" : "the one given is wrong") +
                           "; pass --token T to langground-ctl, or ClientOptions::editor_token)");
  }
  throw PermissionDenied("server '" + server_name_ +
                         "' serves its scenarios read-only; start it with --allow-edit (every client "
                         "may edit) or --editor-token T (requests carrying T may edit)");
}

void ScenarioCommands::check_complete(const sim::Scenario& candidate) {
  std::vector<std::string> problems;
  try {
    sim::validate_scenario(candidate);
  } catch (const std::invalid_argument& e) {
    problems.push_back(e.what());
  }
  const std::vector<std::string> art = art_.missing(candidate);
  problems.insert(problems.end(), art.begin(), art.end());
  if (problems.empty()) {
    try {
      art_.assets(candidate);  // decodes the art (and keeps it for the envs that will use it)
    } catch (const std::exception& e) {
      problems.push_back(e.what());
    }
  }
  if (!problems.empty())
    throw std::invalid_argument("scenario '" + candidate.name + "' is invalid: " + join(problems));
}

void ScenarioCommands::run(const wire::Request& req, wire::Reply& r) {
  const wire::ScenarioArgs& a = req.scenario();
  switch (req.kind()) {
    case wire::REQUEST_SCENARIO_LIST:
      for (const sim::ScenarioSummary& s : store_.list()) {
        wire::ScenarioInfo info;
        info.name(s.name);
        info.version(static_cast<uint32_t>(s.version));
        info.read_only(s.read_only);
        info.summary(s.summary);
        r.scenarios().push_back(std::move(info));
      }
      return;
    case wire::REQUEST_SCENARIO_GET: {
      auto s = store_.get(a.name());
      r.scenario_json() = sim::scenario_to_json(*s);
      put_info(r, *s);
      return;
    }
    case wire::REQUEST_SCENARIO_CREATE: {
      check_can_edit(req);
      const std::string from = a.source().empty() ? sim::ScenarioStore::kBuiltinName : a.source();
      auto s = store_.create_copy(a.name(), from);  // same art as its source, already checked
      generation_.fetch_add(1, std::memory_order_acq_rel);
      put_info(r, *s);
      return;
    }
    case wire::REQUEST_SCENARIO_APPLY: {
      check_can_edit(req);
      sim::Scenario candidate;
      try {
        candidate = sim::decode_scenario_json(a.document(), "scenario document");
      } catch (const std::runtime_error& e) {
        throw std::invalid_argument(e.what());
      }
      sim::check_scenario_name(candidate.name);
      if (candidate.name == sim::ScenarioStore::kBuiltinName)
        throw sim::ScenarioReadOnly("scenario 'benchmark' is the built-in benchmark and read-only; "
                                    "give the document another name");
      check_complete(candidate);
      auto s = store_.apply_json(a.document());
      generation_.fetch_add(1, std::memory_order_acq_rel);
      put_info(r, *s);
      return;
    }
    case wire::REQUEST_SCENARIO_SET: {
      check_can_edit(req);
      std::vector<std::pair<std::string, std::string>> edits;
      for (const wire::FieldEdit& e : a.edits()) edits.emplace_back(e.key(), e.value());
      check_complete(store_.preview_fields(a.name(), edits));
      auto s = store_.set_fields(a.name(), edits);
      generation_.fetch_add(1, std::memory_order_acq_rel);
      put_info(r, *s);
      return;
    }
    case wire::REQUEST_SCENARIO_DELETE:
      check_can_edit(req);
      store_.remove(a.name());
      generation_.fetch_add(1, std::memory_order_acq_rel);
      return;
    default:
      throw std::logic_error("not a scenario request");
  }
}

}  // namespace langground::service
