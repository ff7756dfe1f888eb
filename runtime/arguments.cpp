#include "runtime/arguments.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "lang/units.hpp"

namespace labseq {

namespace {

lang::Dimension dimensionOf(vm::ArgKind k) {
  using D = lang::Dimension;
  switch (k) {
    case vm::ArgKind::Length: return D::Length;
    case vm::ArgKind::Angle: return D::Angle;
    case vm::ArgKind::Time: return D::Time;
    case vm::ArgKind::Force: return D::Force;
    case vm::ArgKind::Torque: return D::Torque;
    default: return D::None;
  }
}

}  // namespace

bool parseArguments(const vm::Program& program, const vm::Function& fn, const std::vector<std::string>& args,
                    std::vector<vm::Value>& out, std::string& error) {
  out.clear();
  if (args.size() != fn.params.size()) {
    error = fn.name + " takes " + std::to_string(fn.params.size()) + " arguments, given " + std::to_string(args.size());
    return false;
  }
  for (std::size_t i = 0; i < args.size(); ++i) {
    const auto& p = fn.params[i];
    const std::string& a = args[i];
    vm::Value v;
    auto fail = [&](const std::string& why) {
      error = "argument " + std::to_string(i + 1) + " (" + p.name + ": " + vm::argKindName(p.kind) + ") '" + a + "': " + why;
      return false;
    };
    if (p.kind == vm::ArgKind::Device || p.kind == vm::ArgKind::Color) {
      int idx = -1;
      if (p.kind == vm::ArgKind::Device) idx = program.findDevice(a);
      else
        for (std::size_t c = 0; c < program.colors.size(); ++c)
          if (program.colors[c].name == a) idx = static_cast<int>(c);
      if (idx < 0) return fail(std::string("no such ") + vm::argKindName(p.kind));
      v.index = static_cast<uint32_t>(idx);
    } else if (p.kind == vm::ArgKind::Trsf) {
      auto it = std::find(program.globalTrsfNames.begin(), program.globalTrsfNames.end(), a);
      if (it == program.globalTrsfNames.end()) return fail("no such transform");
      v.index = static_cast<uint32_t>(it - program.globalTrsfNames.begin());
    } else {
      double number = 0;
      const char* begin = a.data() + (!a.empty() && a[0] == '+');
      auto [end, ec] = std::from_chars(begin, a.data() + a.size(), number);
      if (ec != std::errc() || !std::isfinite(number)) return fail("not a number");
      std::string_view suffix(end, static_cast<std::size_t>(a.data() + a.size() - end));
      lang::Dimension want = dimensionOf(p.kind);
      if (suffix.empty()) {
        if (want != lang::Dimension::None && number != 0) return fail("needs a unit");
      } else {
        auto unit = lang::unitFromSuffix(suffix);
        if (!unit) return fail("unknown unit");
        if (unit->dim != want) return fail(std::string("is a ") + lang::dimensionName(unit->dim));
        number *= unit->toSI;
      }
      v.number = number;
    }
    out.push_back(v);
  }
  return true;
}

}  // namespace labseq
