#include "runtime/vm/vm.hpp"

#include <cmath>

namespace labseq::vm {

const char* runStateName(RunState s) {
  switch (s) {
    case RunState::Idle: return "idle";
    case RunState::Ready: return "ready";
    case RunState::Suspended: return "running";
    case RunState::Finished: return "finished";
    case RunState::Failed: return "failed";
    case RunState::Aborted: return "aborted";
  }
  return "?";
}

Vm::Vm(const BuiltinTable& builtins, Host& host, StateGate* gate, Limits limits)
    : builtins_(builtins), host_(host), gate_(gate), limits_(limits) {
  frames_.resize(limits_.maxDepth);
}

bool Vm::load(std::shared_ptr<const Program> program, ErrorText& why) {
  if (state_ == RunState::Suspended || state_ == RunState::Ready) {
    why.set("cannot load a program while a function is running");
    return false;
  }
  if (!matchesBuiltins(*program, why)) return false;
  uint32_t maxParams = 0, maxLocals = 0;
  for (const auto& f : program->functions) {
    if (!f) continue;
    maxParams = std::max<uint32_t>(maxParams, static_cast<uint32_t>(f->params.size()));
    maxLocals = std::max<uint32_t>(maxLocals, static_cast<uint32_t>(f->localTrsfNames.size()));
  }
  program_ = std::move(program);
  globalCount_ = static_cast<uint32_t>(program_->globalTrsfInit.size());
  params_.assign(std::size_t(limits_.maxDepth) * maxParams + 1, Value{});
  trsfs_.assign(globalCount_ + std::size_t(limits_.maxDepth) * maxLocals + 1, Eigen::Isometry3d::Identity());
  resetGlobals();
  state_ = RunState::Idle;
  depth_ = 0;
  return true;
}

// The program's code refers to commands by their index in the table it was compiled against: run
// against another table, it would call the wrong commands with operands of the wrong kinds.
bool Vm::matchesBuiltins(const Program& program, ErrorText& why) const {
  const std::size_t count = program.builtinNames.size();
  if (program.builtinSignatures.size() != count) {
    why.set("the program does not record its commands' signatures: it was not made by this compiler");
    return false;
  }
  if (count != builtins_.size()) {
    why.format("the program was compiled against a table of %zu commands, but %zu are registered", count, builtins_.size());
    return false;
  }
  for (std::size_t i = 0; i < count; ++i) {
    const Signature& registered = builtins_.at(static_cast<uint16_t>(i)).signature;
    if (program.builtinNames[i] != registered.name) {
      why.format("the program was compiled against another command table: command %zu is '%s' in the program but '%s' in the registered table",
                 i, program.builtinNames[i].c_str(), registered.name.c_str());
      return false;
    }
    const std::string text = signatureText(registered);
    if (program.builtinSignatures[i] != text) {
      why.format("command '%s' has another signature in the program ('%s') than in the registered table ('%s')",
                 registered.name.c_str(), program.builtinSignatures[i].c_str(), text.c_str());
      return false;
    }
  }
  return true;
}

void Vm::resetGlobals() {
  for (uint32_t i = 0; i < globalCount_; ++i) trsfs_[i] = program_->globalTrsfInit[i];
}

uint32_t Vm::currentLine() const {
  if (!depth_) return 0;
  const Frame& f = frames_[depth_ - 1];
  uint32_t pc = f.pc ? f.pc - 1 : 0;
  return pc < f.fn->lines.size() ? f.fn->lines[pc] : f.fn->line;
}

void Vm::emitEvent(EventKind kind, uint16_t builtin) {
  Event e{kind, currentFunction(), currentLine(), builtin, static_cast<uint16_t>(depth_), {}};
  if (kind == EventKind::Failed || kind == EventKind::Aborted) e.message = error_.view();
  observer_(observerUser_, e);
}

uint32_t Vm::absoluteTrsf(const Operand& op, const Frame& f) const {
  switch (op.source) {
    case Source::GlobalTrsf: return op.index;
    case Source::LocalTrsf: return f.localBase + op.index;
    case Source::Param: return params_[f.paramBase + op.index].index;
    case Source::Const: break;
  }
  return 0;
}

Value Vm::argValue(const Operand& op, const Frame& caller, const Function& fn) const {
  Value v;
  if (op.source == Source::Param) return params_[caller.paramBase + op.index];
  switch (op.kind) {
    case ArgKind::Trsf: v.index = absoluteTrsf(op, caller); break;
    case ArgKind::Device:
    case ArgKind::Color: v.index = op.index; break;
    default: v.number = fn.numbers[op.index]; break;
  }
  return v;
}

bool Vm::pushFrame(uint32_t function, const Operand* args, uint8_t argc, const Frame* caller) {
  if (depth_ >= limits_.maxDepth) {
    error_.format("call depth limit of %u reached calling '%s'", limits_.maxDepth, program_->functions[function]->name.c_str());
    return false;
  }
  const Function* fn = program_->functions[function].get();
  Frame& f = frames_[depth_];
  f.fn = fn;
  f.function = function;
  f.pc = 0;
  f.paramBase = paramTop_;
  f.localBase = globalCount_ + localTop_;
  f.ruleActive = false;
  for (uint8_t i = 0; i < argc; ++i) params_[paramTop_ + i] = argValue(args[i], *caller, *caller->fn);
  paramTop_ += static_cast<uint32_t>(fn->params.size());
  localTop_ += static_cast<uint32_t>(fn->localTrsfNames.size());
  for (std::size_t i = 0; i < fn->localTrsfNames.size(); ++i) trsfs_[f.localBase + i].setIdentity();
  ++depth_;
  emit(EventKind::CallEnter);
  return true;
}

bool Vm::invoke(uint32_t function, std::span<const Value> args) {
  if (state_ == RunState::Suspended || state_ == RunState::Ready || !program_ || function >= program_->functions.size() ||
      !program_->functions[function] || args.size() != program_->functions[function]->params.size())
    return false;
  error_.clear();
  executed_ = 0;
  depth_ = paramTop_ = localTop_ = 0;
  // Global transforms keep their values between invocations (what the robot measured stays valid
  // until the host says otherwise: resetGlobals()).
  for (std::size_t i = 0; i < args.size(); ++i) params_[i] = args[i];
  const Function* fn = program_->functions[function].get();
  Frame& f = frames_[0];
  f = Frame{fn, function, 0, 0, globalCount_, false};
  paramTop_ = static_cast<uint32_t>(fn->params.size());
  localTop_ = static_cast<uint32_t>(fn->localTrsfNames.size());
  for (std::size_t i = 0; i < fn->localTrsfNames.size(); ++i) trsfs_[f.localBase + i].setIdentity();
  depth_ = 1;
  state_ = RunState::Ready;
  emit(EventKind::Started);
  return true;
}

void Vm::unwind(std::string_view why) {
  for (uint32_t i = depth_; i-- > 0;) {
    Frame& f = frames_[i];
    if (f.ruleActive && gate_) gate_->interrupted(f.function, f.fn->rule, why);
    f.ruleActive = false;
  }
}

RunState Vm::fail() {
  unwind(error_.view());
  state_ = RunState::Failed;
  emit(EventKind::Failed);
  depth_ = 0;
  return state_;
}

RunState Vm::run() {
  if (state_ != RunState::Ready) return state_;
  const auto& builtinList = builtins_.all();
  for (;;) {
    Frame& f = frames_[depth_ - 1];
    const Function& fn = *f.fn;
    const Instr& in = fn.code[f.pc++];
    if (++executed_ > limits_.maxInstructions) {
      error_.format("runaway: more than %llu instructions in one invocation", static_cast<unsigned long long>(limits_.maxInstructions));
      return fail();
    }
    switch (in.op) {
      case Op::BUILTIN: {
        const Builtin& b = builtinList[in.b];
        const Operand* ops = fn.operands.data() + in.c;
        if (gate_ && (program_->builtinFlags[in.b] & (kMoves | kDrives))) {
          const Durability d = gate_->durable(error_);
          if (d == Durability::Failed) return fail();
          if (d == Durability::Pending) {  // this instruction again at the next resume()
            --f.pc;
            --executed_;
            waitingForJournal_ = true;
            state_ = RunState::Suspended;
            return state_;
          }
        }
        CallContext ctx(*this, fn, ops, in.a, b.self);
        emit(EventKind::BuiltinStart, in.b);
        ActionStatus s = b.start(ctx, action_);
        // begin refuses before anything moves: only a start that did not fail moved anything.
        if (s != ActionStatus::Failed && (program_->builtinFlags[in.b] & kMoves)) ++motions_;
        if (s == ActionStatus::Running) {
          runningBuiltin_ = in.b;
          runningOps_ = ops;
          runningArgc_ = in.a;
          state_ = RunState::Suspended;
          return state_;
        }
        emit(EventKind::BuiltinEnd, in.b);
        if (s == ActionStatus::Failed) {
          if (error_.empty()) error_.format("%s failed", b.signature.name.c_str());
          return fail();
        }
        if (stepping_) return state_;  // Ready: at the boundary after this statement
        break;
      }
      case Op::CHECKSTATE: {
        const Rule& rule = fn.rule;
        if (gate_ && !gate_->require(f.function, rule, error_)) return fail();
        f.ruleActive = true;
        break;
      }
      case Op::CALL:
        if (!pushFrame(in.b, fn.operands.data() + in.c, in.a, &f)) return fail();
        break;
      case Op::CALLIF: {
        const Operand* ops = fn.operands.data() + in.c;
        const Eigen::Isometry3d& t = trsfs_[absoluteTrsf(ops[0], f)];
        double measured = (ops[1].extra & 1) ? Eigen::AngleAxisd(t.linear()).angle() : t.translation().norm();
        double limit = ops[1].source == Source::Param ? params_[f.paramBase + ops[1].index].number : fn.numbers[ops[1].index];
        bool take = false;
        switch (static_cast<Compare>(ops[1].extra >> 1)) {
          case Compare::Less: take = measured < limit; break;
          case Compare::LessEq: take = measured <= limit; break;
          case Compare::Greater: take = measured > limit; break;
          case Compare::GreaterEq: take = measured >= limit; break;
        }
        if (take && !pushFrame(in.b, ops + 2, in.a, &f)) return fail();
        break;
      }
      case Op::SETTRSF:
      case Op::MULTTRSF: {
        const Operand* ops = fn.operands.data() + in.c;
        Eigen::Isometry3d& dst = trsfs_[absoluteTrsf(ops[0], f)];
        const Eigen::Isometry3d& src = ops[1].kind == ArgKind::Coordspec ? fn.trsfConsts[ops[1].index] : trsfs_[absoluteTrsf(ops[1], f)];
        if (in.op == Op::SETTRSF) dst = src;
        else dst = dst * src;
        break;
      }
      case Op::RET: {
        if (f.ruleActive && gate_) gate_->complete(f.function, fn.rule);
        f.ruleActive = false;
        emit(EventKind::CallReturn);
        paramTop_ = f.paramBase;
        localTop_ = f.localBase - globalCount_;
        if (--depth_ == 0) {
          state_ = RunState::Finished;
          emit(EventKind::Finished);
          return state_;
        }
        break;
      }
    }
  }
}

RunState Vm::resume() {
  if (state_ != RunState::Suspended) return state_;
  if (waitingForJournal_) {
    waitingForJournal_ = false;
    state_ = RunState::Ready;
    return run();
  }
  const Builtin& b = builtins_.at(runningBuiltin_);
  CallContext ctx(*this, *frames_[depth_ - 1].fn, runningOps_, runningArgc_, b.self);
  ActionStatus s = b.running ? b.running(ctx, action_) : ActionStatus::Succeeded;
  if (s == ActionStatus::Running) return state_;
  emit(EventKind::BuiltinEnd, runningBuiltin_);
  if (s == ActionStatus::Failed) {
    if (error_.empty()) error_.format("%s failed", b.signature.name.c_str());
    return fail();
  }
  state_ = RunState::Ready;
  if (stepping_) return state_;
  return run();
}

void Vm::abort(std::string_view reason) {
  if (state_ != RunState::Suspended && state_ != RunState::Ready) return;
  if (state_ == RunState::Suspended && !waitingForJournal_) {
    const Builtin& b = builtins_.at(runningBuiltin_);
    CallContext ctx(*this, *frames_[depth_ - 1].fn, runningOps_, runningArgc_, b.self);
    if (b.halted) b.halted(ctx, action_);
  }
  waitingForJournal_ = false;
  error_.set(reason);
  unwind(reason);
  state_ = RunState::Aborted;
  emit(EventKind::Aborted);
  depth_ = 0;
}

}  // namespace labseq::vm
