#pragma once
// The loop's reply vocabulary, shared by every transport: replies and execution records are JSON,
// errors carry one of these codes (they are the JSON-RPC front end's codes, docs/server.md; the
// SiLA 2 front end maps each to a defined execution error, docs/sila.md).
#include <nlohmann/json.hpp>
#include <string>

namespace labseq::control {

using json = nlohmann::json;

// JSON-RPC 2.0's own codes, and ours in its implementation-defined range -32000..-32099.
namespace code {
inline constexpr int kParseError = -32700;
inline constexpr int kInvalidRequest = -32600;
inline constexpr int kMethodNotFound = -32601;
inline constexpr int kInvalidParams = -32602;
inline constexpr int kInternal = -32603;
inline constexpr int kUnauthenticated = -32001;  // authenticate first / wrong token
inline constexpr int kLockRequired = -32002;     // the call needs the control lock; data.holder
inline constexpr int kBusy = -32003;             // a function is running (one at a time)
inline constexpr int kStateRefused = -32004;     // REQUIRES failed: data.function, data.failures[attribute,value,required]
inline constexpr int kCheckRefused = -32005;     // the checker refused: data.diagnostics
inline constexpr int kDeviceFault = -32006;      // a command failed: data.device, data.command, data.file, data.line
inline constexpr int kEmergencyStop = -32007;    // the emergency stop is latched: reset it first
inline constexpr int kNoSuchFunction = -32008;
inline constexpr int kNoSuchExecution = -32009;
inline constexpr int kFrameTooLarge = -32010;
inline constexpr int kOverloaded = -32011;       // the loop's command queue is full: retry
inline constexpr int kAborted = -32012;          // the execution was aborted (by abort or emergency stop)
inline constexpr int kExecutionFailed = -32013;  // failed for another reason (runaway, journal I/O)
inline constexpr int kInterrupted = -32014;      // the server stopped while it ran (found in the journal at restart)
inline constexpr int kNotRunning = -32015;       // pause/resume/abort without an execution
inline constexpr int kOperatorOnly = -32016;     // an operator action: the state machine cannot vouch for it (docs/host.md)
}  // namespace code

struct RpcError {
  int code = 0;
  std::string message;
  json data;  // null if none
};

}  // namespace labseq::control
