// Exceptions thrown by the langground client SDK. Every message says what was being done, where
// (server, domain, env) and, for server errors, the server's own explanation.
#pragma once

#include <stdexcept>
#include <string>

namespace langground {

// Mirrors the wire protocol's error codes.
enum class ErrorCode {
  kNone,
  kVersionMismatch,
  kNotConnected,
  kUnknownEnv,
  kNotOwner,
  kInvalidAction,
  kInvalidArgument,
  kEpisodeOver,
  kNotReset,
  kCapacity,
  kBackendUnavailable,
  kUnknownRequest,
  kInternal,
  kScenarioNotFound,
  kScenarioExists,
  kScenarioReadOnly,
  kScenarioInvalid,   // the message lists every offending field and value
  kPermissionDenied,  // scenario edits not enabled for this client (the message says how)
};
const char* to_string(ErrorCode code);

// Base class of everything the SDK throws.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

// No answer in time (no server found, a reply that did not come).
class TimeoutError : public Error {
 public:
  explicit TimeoutError(const std::string& what) : Error(what) {}
};

// The server answered with an error; server_message() is its text, verbatim.
class ServerError : public Error {
 public:
  ServerError(ErrorCode code, const std::string& what, const std::string& server_message)
      : Error(what), code_(code), server_message_(server_message) {}
  ErrorCode code() const { return code_; }
  const std::string& server_message() const { return server_message_; }

 private:
  ErrorCode code_;
  std::string server_message_;
};

// The server speaks another protocol version (the message states both).
class VersionMismatchError : public ServerError {
 public:
  using ServerError::ServerError;
};

}  // namespace langground
