#include "runtime/arguments.hpp"

#include <algorithm>

#include "devices/common/units.hpp"

namespace labseq {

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
      // A quantity as a script writes it: the units of the language, a plain number only where
      // none is wanted or for 0.
      std::string why;
      if (!units::parse(a, vm::dimensionOf(p.kind), units::Plain::ZeroFits, v.number, why))
        return fail(why);
    }
    out.push_back(v);
  }
  return true;
}

}  // namespace labseq
