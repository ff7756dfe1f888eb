#include "runtime/sila/actions_feature.hpp"

#include <cctype>
#include <filesystem>

#include "lang/statecheck.hpp"

namespace labseq::sila {

namespace {
std::string xmlEscaped(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

bool inActionsFolder(const std::string& file) {
  for (const auto& part : std::filesystem::path(file).parent_path())
    if (part == "actions") return true;
  return false;
}

// The defined execution errors of every action: those of FunctionRunner.RunFunction.
constexpr const char* kErrors[][2] = {
    {"StateRefused", "The state machine refused the action: a REQUIRES did not hold (the message names each attribute)."},
    {"CheckRefused", "The script database does not pass the checker; the message gives the diagnostics."},
    {"DeviceFault", "A command of the robot failed; the message names the device, the command, the file and the line."},
    {"Busy", "Another function is running (one at a time, whichever front end started it)."},
    {"EmergencyStopLatched", "The emergency stop is latched: reset it first."},
    {"NoSuchFunction", "The script database no longer has this action (reloaded since)."},
    {"Aborted", "The action was cancelled or stopped by the emergency stop; the robot is stopped."},
    {"ExecutionFailed", "The action failed for another reason; the message says where and why."},
};
}  // namespace

std::string silaIdentifier(const std::string& name) {
  std::string out;
  for (char c : name)
    if (std::isalnum(static_cast<unsigned char>(c))) out += c;
  while (!out.empty() && !std::isalpha(static_cast<unsigned char>(out[0]))) out.erase(0, 1);
  if (!out.empty()) out[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(out[0])));
  return out;
}

ActionsFeature makeActionsFeature(const vm::Program& program) {
  ActionsFeature f;
  std::string commands;
  for (uint32_t i = 0; i < program.functions.size(); ++i) {
    const auto& fn = program.functions[i];
    if (!fn || !inActionsFolder(fn->file) || silaIdentifier(fn->name) != fn->name) continue;
    ActionCommand c{fn->name, {}};
    const std::string summary = lang::formatSummary(program, lang::summarize(program, i));
    commands += "  <Command>\n    <Identifier>" + fn->name + "</Identifier>\n    <DisplayName>" + fn->name +
                "</DisplayName>\n    <Description>The Table II action " + fn->name + " (" + xmlEscaped(fn->file) + ":" +
                std::to_string(fn->line) + ")" + (summary.empty() ? "" : ": " + xmlEscaped(summary)) +
                "</Description>\n    <Observable>Yes</Observable>\n";
    for (const auto& p : fn->params) {
      std::string id = silaIdentifier(p.name);
      if (id.empty()) id = "Parameter" + std::to_string(c.params.size() + 1);
      commands += "    <Parameter>\n      <Identifier>" + id + "</Identifier>\n      <DisplayName>" + id +
                  "</DisplayName>\n      <Description>" + xmlEscaped(p.name) + " (" + vm::argKindName(p.kind) +
                  "), as the script language writes it</Description>\n      <DataType>\n        <Basic>String</Basic>\n      </DataType>\n    </Parameter>\n";
      c.params.push_back(id);
    }
    commands +=
        "    <Response>\n      <Identifier>Execution</Identifier>\n      <DisplayName>Execution</DisplayName>\n      <Description>The number of the "
        "execution in labseq's journal.</Description>\n      <DataType>\n        <Basic>Integer</Basic>\n      </DataType>\n    </Response>\n"
        "    <Response>\n      <Identifier>Status</Identifier>\n      <DisplayName>Status</DisplayName>\n      <Description>How it ended: "
        "finished.</Description>\n      <DataType>\n        <Basic>String</Basic>\n      </DataType>\n    </Response>\n    <DefinedExecutionErrors>\n";
    for (const auto& e : kErrors) commands += std::string("      <Identifier>") + e[0] + "</Identifier>\n";
    commands += "    </DefinedExecutionErrors>\n  </Command>\n";
    f.commands.push_back(std::move(c));
  }
  f.fdl = "<?xml version=\"1.0\" encoding=\"utf-8\" ?>\n"
          "<Feature SiLA2Version=\"1.0\" FeatureVersion=\"1.0\" MaturityLevel=\"Draft\" Originator=\"org.labseq\" Category=\"robot\"\n"
          "         xmlns=\"http://www.sila-standard.org\" xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\"\n"
          "         xsi:schemaLocation=\"http://www.sila-standard.org https://gitlab.com/SiLA2/sila_base/raw/master/schema/FeatureDefinition.xsd\">\n"
          "  <Identifier>LabActions</Identifier>\n  <DisplayName>Lab Actions</DisplayName>\n"
          "  <Description>The actions of the lab (Table II), one command each, made from labseq's script database at start and at "
          "every reload. Each runs like FunctionRunner.RunFunction with that function.</Description>\n" +
          commands;
  for (const auto& e : kErrors)
    f.fdl += std::string("  <DefinedExecutionError>\n    <Identifier>") + e[0] + "</Identifier>\n    <DisplayName>" + e[0] +
             "</DisplayName>\n    <Description>" + e[1] + "</Description>\n  </DefinedExecutionError>\n";
  f.fdl += "</Feature>\n";
  return f;
}

}  // namespace labseq::sila
