#pragma once
// The feature of the Table II actions, made at start (and at every reload) from the script
// database: one observable command per action, so that process control sees `HoldTubePipette` as
// a command of its own. Its FDL is served by GetFeatureDefinition like the built-in ones; its calls
// are handled through gRPC's generic API (it is not known at build time): every parameter is a
// String at the field number of its position (SiLA 2 Part B), read field by field from the wire,
// and the responses have the shape of FunctionRunner.RunFunction's (Execution, Status).
#include <string>
#include <vector>

#include "runtime/vm/bytecode.hpp"

namespace labseq::sila {

inline constexpr const char* kActionsFeature = "org.labseq/robot/LabActions/v1";
inline constexpr const char* kActionsService = "sila2.org.labseq.robot.labactions.v1.LabActions";

struct ActionCommand {
  std::string name;                // the function and the command identifier, e.g. HoldTubePipette
  std::vector<std::string> params; // the parameters' identifiers, in order
};

struct ActionsFeature {
  std::string fdl;
  std::vector<ActionCommand> commands;
};

// The actions: the functions of `program` whose file lies in a folder named `actions`
// (scripts/actions/ holds the 21 of Table II), whose names are SiLA identifiers.
ActionsFeature makeActionsFeature(const vm::Program& program);

// `name` as a SiLA identifier ([A-Z][a-zA-Z0-9]*): the first letter upper case, other characters
// dropped; empty if nothing is left.
std::string silaIdentifier(const std::string& name);

}  // namespace labseq::sila
