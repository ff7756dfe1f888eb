#include "runtime/vm/disasm.hpp"

#include <cstdio>
#include <ostream>

namespace labseq::vm {

namespace {

std::string fmtPose(const Eigen::Isometry3d& t) {
  Eigen::Vector3d p = t.translation() * 1000.0;
  Eigen::Vector3d rpy = t.linear().eulerAngles(2, 1, 0) * (180.0 / 3.14159265358979323846);
  char buf[128];
  std::snprintf(buf, sizeof buf, "(%.3gmm %.3gmm %.3gmm | rz %.3gdeg ry %.3gdeg rx %.3gdeg)", p.x(), p.y(), p.z(), rpy[0], rpy[1], rpy[2]);
  return buf;
}

std::string operand(const Program& prog, const Function& fn, const Operand& op) {
  char buf[64];
  auto slot = [&](const char* what) {
    std::string s;
    if (op.source == Source::GlobalTrsf) s = prog.globalTrsfNames[op.index];
    else if (op.source == Source::LocalTrsf) s = "local:" + fn.localTrsfNames[op.index];
    else if (op.source == Source::Param) s = "param:" + fn.params[op.index].name;
    return std::string(what) + " " + s;
  };
  if (op.source == Source::Param && op.kind != ArgKind::Trsf) return std::string(argKindName(op.kind)) + " param:" + fn.params[op.index].name;
  switch (op.kind) {
    case ArgKind::Number:
    case ArgKind::Length:
    case ArgKind::Angle:
    case ArgKind::Time:
    case ArgKind::Force:
    case ArgKind::Torque:
      std::snprintf(buf, sizeof buf, "%s %g", argKindName(op.kind), fn.numbers[op.index]);
      return buf;
    case ArgKind::Device: return "device " + prog.devices[op.index].name;
    case ArgKind::Color: return "color " + prog.colors[op.index].name;
    case ArgKind::Trsf: return slot("trsf");
    case ArgKind::Coordspec:
    case ArgKind::TrsfValue: return "const " + fmtPose(fn.trsfConsts[op.index]);
    case ArgKind::Keyword: return "keyword #" + std::to_string(op.index);
    case ArgKind::String:
    case ArgKind::Symbol: return "\"" + fn.strings[op.index] + "\"";
    case ArgKind::ForceCtrl:
    case ArgKind::ForceAbort: {
      const ForceSpec& f = fn.forceSpecs[op.index];
      std::snprintf(buf, sizeof buf, "%s mask=%#x", op.kind == ArgKind::ForceCtrl ? "ctrl" : "abort",
                    op.kind == ArgKind::ForceCtrl ? f.ctrlMask : f.abortMask);
      return buf;
    }
    case ArgKind::Poseq: {
      const Poseq& pq = fn.poseqs[op.index];
      std::string s = "poseq";
      for (uint32_t k = 0; k < pq.count; ++k) {
        const PoseFactor& pf = fn.poseFactors[pq.first + k];
        s += k ? " * " : " ";
        std::string term;
        if (pf.kind == PoseFactor::Kind::Trsf) {
          if (pf.source == Source::GlobalTrsf) term = prog.globalTrsfNames[pf.index];
          else if (pf.source == Source::LocalTrsf) term = fn.localTrsfNames[pf.index];
          else term = fn.params[pf.index].name;
        } else {
          term = pf.source == Source::Param ? fn.params[pf.index].name : prog.devices[pf.index].name;
          if (pf.kind == PoseFactor::Kind::DeviceFrame)
            term += "." + (pf.source == Source::Param ? fn.strings[pf.frame] : prog.devices[pf.index].frames[pf.frame].name);
        }
        s += pf.inverse ? "inv(" + term + ")" : term;
      }
      return s;
    }
  }
  return "?";
}

}  // namespace

void disassemble(std::ostream& out, const Program& prog, const Function& fn) {
  out << "function " << fn.name << " (" << fn.file << ":" << fn.line << ")";
  if (!fn.params.empty()) {
    out << " params:";
    for (auto& p : fn.params) out << ' ' << p.name << ':' << argKindName(p.kind);
  }
  out << "  " << fn.code.size() << " instructions, " << fn.operands.size() << " operands\n";
  for (std::size_t pc = 0; pc < fn.code.size(); ++pc) {
    const Instr& in = fn.code[pc];
    char head[64];
    std::snprintf(head, sizeof head, "  %4zu  line %-4u %-10s", pc, fn.lines[pc], opName(in.op));
    out << head;
    switch (in.op) {
      case Op::CHECKSTATE: {
        const Rule& r = fn.rule;
        out << " REQUIRES";
        for (auto [a, v] : r.requires_) out << ' ' << prog.attributes[a].name << '=' << prog.attributes[a].values[v];
        out << " CHANGES";
        for (auto [a, v] : r.changes) out << ' ' << prog.attributes[a].name << '=' << prog.attributes[a].values[v];
        break;
      }
      case Op::BUILTIN:
        out << ' ' << prog.builtinNames[in.b];
        for (uint8_t i = 0; i < in.a; ++i) out << (i ? ", " : " ") << operand(prog, fn, fn.operands[in.c + i]);
        break;
      case Op::CALL:
      case Op::CALLIF: {
        uint32_t first = in.c;
        if (in.op == Op::CALLIF) {
          const Operand& lim = fn.operands[in.c + 1];
          static const char* cmp[4] = {"<", "<=", ">", ">="};
          out << ((lim.extra & 1) ? " ROT " : " TRANS ") << operand(prog, fn, fn.operands[in.c]) << ' ' << cmp[(lim.extra >> 1) & 3]
              << ' ' << operand(prog, fn, lim) << " ->";
          first += 2;
        }
        out << ' ' << (prog.functions[in.b] ? prog.functions[in.b]->name : "#" + std::to_string(in.b));
        for (uint8_t i = 0; i < in.a; ++i) out << (i ? ", " : " ") << operand(prog, fn, fn.operands[first + i]);
        break;
      }
      case Op::SETTRSF:
      case Op::MULTTRSF:
        out << ' ' << operand(prog, fn, fn.operands[in.c]) << " <- " << operand(prog, fn, fn.operands[in.c + 1]);
        break;
      case Op::RET: break;
    }
    out << '\n';
  }
}

}  // namespace labseq::vm
