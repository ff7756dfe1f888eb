#include "runtime/vm/bytecode.hpp"

namespace labseq::vm {

const char* opName(Op op) {
  switch (op) {
#define LABSEQ_OP_NAME(name, operands, effect) \
  case Op::name: return #name;
    LABSEQ_OPCODES(LABSEQ_OP_NAME)
#undef LABSEQ_OP_NAME
  }
  return "?";
}

const char* opOperands(Op op) {
  switch (op) {
#define LABSEQ_OP_OPERANDS(name, operands, effect) \
  case Op::name: return operands;
    LABSEQ_OPCODES(LABSEQ_OP_OPERANDS)
#undef LABSEQ_OP_OPERANDS
  }
  return "";
}

const char* opEffect(Op op) {
  switch (op) {
#define LABSEQ_OP_EFFECT(name, operands, effect) \
  case Op::name: return effect;
    LABSEQ_OPCODES(LABSEQ_OP_EFFECT)
#undef LABSEQ_OP_EFFECT
  }
  return "";
}

int Program::findFunction(std::string_view name) const {
  for (std::size_t i = 0; i < functions.size(); ++i)
    if (functions[i] && functions[i]->name == name) return static_cast<int>(i);
  return -1;
}

int Program::findDevice(std::string_view name) const {
  for (std::size_t i = 0; i < devices.size(); ++i)
    if (devices[i].name == name) return static_cast<int>(i);
  return -1;
}

int Program::findAttribute(std::string_view name) const {
  for (std::size_t i = 0; i < attributes.size(); ++i)
    if (attributes[i].name == name) return static_cast<int>(i);
  return -1;
}

}  // namespace labseq::vm
