#include "runtime/vm/builtin.hpp"

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "devices/common/copy_text.hpp"
#include "runtime/vm/vm.hpp"

namespace labseq::vm {

void ErrorText::set(std::string_view text) {
  copyText(text, buf_, sizeof buf_);
  len_ = std::strlen(buf_);
}

void ErrorText::format(const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  int n = std::vsnprintf(buf_, sizeof buf_, fmt, ap);
  va_end(ap);
  if (n < 0) n = 0;
  // vsnprintf cuts at a byte: take the cut back to the last whole character
  len_ = static_cast<std::size_t>(n) < sizeof buf_ ? static_cast<std::size_t>(n) : utf8Complete({buf_, sizeof buf_ - 1});
  buf_[len_] = 0;
}

const char* argKindName(ArgKind k) {
  switch (k) {
    case ArgKind::Number: return "number";
    case ArgKind::Length: return "length";
    case ArgKind::Angle: return "angle";
    case ArgKind::Time: return "time";
    case ArgKind::Force: return "force";
    case ArgKind::Torque: return "torque";
    case ArgKind::Device: return "device";
    case ArgKind::Color: return "color";
    case ArgKind::Trsf: return "trsf";
    case ArgKind::Coordspec: return "coordspec";
    case ArgKind::TrsfValue: return "coordspec or trsf";
    case ArgKind::Poseq: return "position equation";
    case ArgKind::Keyword: return "keyword";
    case ArgKind::String: return "string";
    case ArgKind::ForceCtrl: return "[CTRL,...]";
    case ArgKind::ForceAbort: return "[ABORT,...]";
    case ArgKind::Symbol: return "name";
  }
  return "?";
}

bool isScalarKind(ArgKind k) { return k <= ArgKind::Torque; }

std::string signatureText(const Signature& s) {
  std::string text = s.name;
  for (const auto& p : s.params) {
    text += ' ';
    text += argKindName(p.kind);
    if (!p.keywords.empty()) {
      text += '(';
      for (std::size_t i = 0; i < p.keywords.size(); ++i) text += (i ? "|" : "") + p.keywords[i];
      text += ')';
    }
    if (p.optional) text += '?';
  }
  text += " flags=" + std::to_string(s.flags);
  return text;
}

double CallContext::number(int i) const {
  const Operand& op = ops_[i];
  return op.source == Source::Param ? vm_.param(vm_.top(), op.index).number : fn_.numbers[op.index];
}

uint32_t CallContext::device(int i) const {
  const Operand& op = ops_[i];
  return op.source == Source::Param ? vm_.param(vm_.top(), op.index).index : op.index;
}

uint32_t CallContext::color(int i) const { return device(i); }

Eigen::Isometry3d& CallContext::trsf(int i) const {
  const Operand& op = ops_[i];
  const Frame& f = vm_.top();
  switch (op.source) {
    case Source::GlobalTrsf: return vm_.trsfSlot(op.index);
    case Source::LocalTrsf: return vm_.trsfSlot(f.localBase + op.index);
    default: return vm_.trsfSlot(vm_.param(f, op.index).index);
  }
}

Eigen::Isometry3d CallContext::trsfValue(int i) const {
  const Operand& op = ops_[i];
  if (op.kind == ArgKind::Coordspec) return fn_.trsfConsts[op.index];
  return trsf(i);
}

bool CallContext::pose(int i, Eigen::Isometry3d& out) const {
  const Poseq& pq = fn_.poseqs[ops_[i].index];
  const Program& prog = vm_.program();
  const Frame& f = vm_.top();
  out.setIdentity();
  for (uint32_t k = 0; k < pq.count; ++k) {
    const PoseFactor& pf = fn_.poseFactors[pq.first + k];
    Eigen::Isometry3d term;
    if (pf.kind == PoseFactor::Kind::Trsf) {
      uint32_t slot = pf.source == Source::GlobalTrsf ? pf.index
                      : pf.source == Source::LocalTrsf ? f.localBase + pf.index
                                                       : vm_.param(f, pf.index).index;
      term = vm_.trsfSlot(slot);
    } else {
      uint32_t dev = pf.source == Source::Param ? vm_.param(f, pf.index).index : pf.index;
      term = vm_.host().deviceFrame(dev);
      if (pf.kind == PoseFactor::Kind::DeviceFrame) {
        const Device& d = prog.devices[dev];
        const DeviceFrameDef* frame = nullptr;
        if (pf.source == Source::Param) {
          const std::string& name = fn_.strings[pf.frame];
          for (const auto& fr : d.frames)
            if (fr.name == name) frame = &fr;
          if (!frame) {
            error().format("device '%s' has no frame '%s'", d.name.c_str(), name.c_str());
            return false;
          }
        } else {
          frame = &d.frames[pf.frame];
        }
        term = term * frame->pose;
      }
    }
    out = out * (pf.inverse ? term.inverse(Eigen::Isometry) : term);
  }
  return true;
}

const ForceSpec& CallContext::force(int i) const { return fn_.forceSpecs[ops_[i].index]; }
std::string_view CallContext::text(int i) const { return fn_.strings[ops_[i].index]; }
const Program& CallContext::program() const { return vm_.program(); }
uint32_t CallContext::line() const { return vm_.currentLine(); }
ErrorText& CallContext::error() const { return vm_.errorText(); }

uint16_t BuiltinTable::add(Builtin builtin) {
  const std::string& name = builtin.signature.name;
  if (!builtin.start) throw std::logic_error("builtin without start: " + name);
  if (entries_.size() >= kSubcommandWord) throw std::logic_error("too many builtins");
  auto index = static_cast<uint16_t>(entries_.size());
  if (auto space = name.find(' '); space != std::string::npos) {
    std::string_view word = std::string_view(name).substr(0, space);
    auto [value, added] = byName_.insert(word, kSubcommandWord);
    if (!added && *value != kSubcommandWord) throw std::logic_error("builtin word is both a command and takes sub-commands: " + std::string(word));
  }
  auto [value, added] = byName_.insert(name, index);
  if (!added) throw std::logic_error(*value == kSubcommandWord ? "builtin word is both a command and takes sub-commands: " + name : "builtin registered twice: " + name);
  entries_.push_back(std::move(builtin));
  return index;
}

const Builtin* BuiltinTable::find(std::string_view name) const {
  int i = indexOf(name);
  return i < 0 ? nullptr : &entries_[static_cast<std::size_t>(i)];
}

int BuiltinTable::indexOf(std::string_view name) const {
  const uint16_t* i = byName_.find(name);
  return i && *i != kSubcommandWord ? *i : -1;
}

int BuiltinTable::indexOf(std::string_view word, std::string_view sub) const {
  char key[64];  // longer than any registered name: then it is not one
  if (word.size() + 1 + sub.size() > sizeof key) return -1;
  std::copy(word.begin(), word.end(), key);
  key[word.size()] = ' ';
  std::copy(sub.begin(), sub.end(), key + word.size() + 1);
  return indexOf(std::string_view(key, word.size() + 1 + sub.size()));
}

bool BuiltinTable::hasSubcommands(std::string_view word) const {
  const uint16_t* i = byName_.find(word);
  return i && *i == kSubcommandWord;
}

void BuiltinTable::setRange(std::string_view command, std::size_t param, Range range) {
  int i = indexOf(command);
  if (i < 0 || param >= entries_[static_cast<std::size_t>(i)].signature.params.size())
    throw std::logic_error("setRange: no parameter " + std::to_string(param) + " of '" + std::string(command) + "'");
  ranges_.push_back({static_cast<uint16_t>(i), param, range});
}

void BuiltinTable::setSelf(std::string_view name, void* self) {
  int i = indexOf(name);
  if (i >= 0) entries_[static_cast<std::size_t>(i)].self = self;
}

}  // namespace labseq::vm
