#include "langground/errors.h"

namespace langground {

const char* to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::kNone: return "none";
    case ErrorCode::kVersionMismatch: return "version mismatch";
    case ErrorCode::kNotConnected: return "not connected";
    case ErrorCode::kUnknownEnv: return "unknown env";
    case ErrorCode::kNotOwner: return "not owner";
    case ErrorCode::kInvalidAction: return "invalid action";
    case ErrorCode::kInvalidArgument: return "invalid argument";
    case ErrorCode::kEpisodeOver: return "episode over";
    case ErrorCode::kNotReset: return "not reset";
    case ErrorCode::kCapacity: return "capacity";
    case ErrorCode::kBackendUnavailable: return "backend unavailable";
    case ErrorCode::kUnknownRequest: return "unknown request";
    case ErrorCode::kInternal: return "internal";
    case ErrorCode::kScenarioNotFound: return "scenario not found";
    case ErrorCode::kScenarioExists: return "scenario exists";
    case ErrorCode::kScenarioReadOnly: return "scenario read-only";
    case ErrorCode::kScenarioInvalid: return "scenario invalid";
    case ErrorCode::kPermissionDenied: return "permission denied";
  }
  return "unknown";
}

}  // namespace langground
