// The scenario commands of the wire protocol (REQUEST_SCENARIO_*): list, get, create, apply, set,
// delete, with the server's edit permissions and validation of the art against the WAD. Every
// change is checked completely before the store commits it, so a rejected change alters nothing.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include "server/service/scenario_art.h"
#include "server/sim/scenario_store.h"

namespace langground::wire {
class Request;
class Reply;
}  // namespace langground::wire

namespace langground::service {

struct EditPolicy {
  bool allow_edit = false;   // every client may edit
  std::string editor_token;  // else: requests carrying this token may edit
};

class ScenarioCommands {
 public:
  ScenarioCommands(sim::ScenarioStore& store, ScenarioArt& art, EditPolicy policy,
                   std::string server_name);

  // Answers one scenario request into `reply` (header already filled by the caller): error code
  // and message, or the result fields. Never throws.
  void handle(const wire::Request& req, wire::Reply& reply);

  // Bumped after every committed change; envs compare it to find out cheaply whether their
  // scenario may have a newer version.
  uint64_t generation() const { return generation_.load(std::memory_order_acquire); }

 private:
  void run(const wire::Request& req, wire::Reply& reply);
  void check_can_edit(const wire::Request& req) const;
  // validate_scenario and the art check together: one std::invalid_argument listing every problem.
  void check_complete(const sim::Scenario& candidate);

  sim::ScenarioStore& store_;
  ScenarioArt& art_;
  EditPolicy policy_;
  std::string server_name_;
  std::atomic<uint64_t> generation_{0};
};

}  // namespace langground::service
