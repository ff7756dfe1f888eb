#pragma once
// The benchmark database that bench_lint and bench_fmt generate: a declarations file, then files
// of functions of a realistic statement mix (motions, force motions, calls, callif, transforms,
// vision, pushspeed and popspeed kept balanced), and for bench_lint's anchor the same program in Lua.
#include <sstream>
#include <string>
#include <vector>

namespace labseq::bench {

inline const char* kDecls = R"(# Declarations shared by every generated file.
attribute holding in {false, charger, sampler, pipette, scanner} = charger
attribute gripper in {empty, nunc, cedex} = empty
attribute tubeempty in {true, false} = true  reasonability
color blue angle 215deg
color red angle 20deg
trsf lidgrip = 0 0 120mm 0 180deg 0
trsf disp = 0 0 0 0 0 0
trsf approach = 0 0 -50mm 0 0 0
trsf camera = 0 0 300mm 180deg 0 0
trsf via = 10mm 20mm 0 0 0 0
trsf stop = 20mm 0 0 0 0 0
device centrifuge
  station 4.20m 1.35m 90deg
  base 600mm 0 400mm 0 0 90deg
  frame lid 0 0 100mm 0 0 0
  frame rotor 0 0 50mm 0 0 0
end
device rack
  station 1.20m 3.35m 0deg
  base 500mm 100mm 300mm 0 0 0
  frame slot1 10mm 0 0 0 0 0
  frame slot2 20mm 0 0 0 0 0
end
function Leaf0(at: device, depth: length)
  move at * approach
  fmove [ABORT, fz=15N] at * lidgrip
end
function Leaf1(at: device, depth: length)
  movej at * approach
end
function Leaf2(at: device, depth: length)
  mobile move at
end
)";
inline constexpr int kDeclLines = 30;

// A realistic statement, and the same in Lua.
struct Stmt {
  std::string seq, lua;
};

inline Stmt statement(int fn, int i) {
  switch ((fn * 7 + i) % 16) {
    case 0: return {"  move centrifuge * disp * lidgrip", "  move(centrifuge * disp * lidgrip)"};
    case 1: return {"  movej rack.slot1 * inv(lidgrip)", "  movej(rack.slot1 * inv(lidgrip))"};
    case 2: return {"  fmove [CTRL, fz=-5N] [ABORT, fz=15N, f=30N] centrifuge.lid * lidgrip",
                    "  fmove({ctrl={fz=-5}, abort={fz=15, f=30}}, centrifuge.lid * lidgrip)"};
    case 3: return {"  call Leaf" + std::to_string(i % 3) + " centrifuge 35mm", "  Leaf" + std::to_string(i % 3) + "(centrifuge, 0.035)"};
    case 4: return {"  pushspeed 0.5", "  pushspeed(0.5)"};
    case 5: return {"  popspeed", "  popspeed()"};
    case 6: return {"  newtrsf t" + std::to_string(i) + " 0 0 " + std::to_string(i % 50) + "mm 0 0 0",
                    "  local t" + std::to_string(i) + " = trsf(0, 0, " + std::to_string(i % 50) + "e-3, 0, 0, 0)"};
    case 7: return {"  settrsf disp 0 0 5mm 0 0 10deg", "  settrsf(disp, 0, 0, 5e-3, 0, 0, rad(10))"};
    case 8: return {"  multtrsf disp approach", "  multtrsf(disp, approach)"};
    case 9: return {"  open", "  open()"};
    case 10: return {"  close   # grip the tube", "  close()   -- grip the tube"};
    case 11: return {"  callif TRANS disp < 5mm Leaf1 rack 2mm", "  if norm(disp) < 5e-3 then Leaf1(rack, 2e-3) end"};
    case 12: return {"  mobile move centrifuge", "  mobile.move(centrifuge)"};
    case 13: return {"  centermodel centrifuge disp camera * centrifuge", "  centermodel(centrifuge, disp, camera * centrifuge)"};
    case 14: return {"  circle approach via stop rack * lidgrip", "  circle(approach, via, stop, rack * lidgrip)"};
    default: return {"  wait 2s", "  wait(2)"};
  }
}

// The files' texts: decl.seq's first, then `files` files of `fnPerFile` functions of `linesPerFn`
// lines each (function and end included). Optionally the equivalent Lua into `lua`, one program.
inline std::vector<std::string> generateTexts(int files, int fnPerFile, int linesPerFn, std::string* lua = nullptr) {
  std::vector<std::string> texts{kDecls};
  if (lua) *lua = "-- generated\n";
  for (int f = 0; f < files; ++f) {
    std::ostringstream out;
    for (int k = 0; k < fnPerFile; ++k) {
      int fn = f * fnPerFile + k;
      out << "function Action" << fn << "\n";
      if (lua) *lua += "function Action" + std::to_string(fn) + "()\n";
      int body = linesPerFn - 2;
      // checkstate first; pushspeed/popspeed kept balanced.
      out << "  checkstate REQUIRES holding=false, gripper=nunc CHANGES gripper=empty\n";
      if (lua) *lua += "  checkstate{requires={holding='false', gripper='nunc'}, changes={gripper='empty'}}\n";
      int depth = 0;
      for (int i = 1; i < body; ++i) {
        Stmt s = statement(fn, i);
        bool isPush = s.seq == "  pushspeed 0.5", isPop = s.seq == "  popspeed";
        if (isPop && depth == 0) s = statement(fn, i + 5);
        if (isPush && i >= body - 2) s = {"  open", "  open()"};
        if (s.seq == "  pushspeed 0.5") ++depth;
        if (s.seq == "  popspeed") --depth;
        if (i == body - 1)
          while (depth > 0) {  // close what is open on the last body line
            --depth;
            s = {"  popspeed", "  popspeed()"};
          }
        out << s.seq << "\n";
        if (lua) *lua += s.lua + "\n";
      }
      out << "end\n";
      if (lua) *lua += "end\n";
    }
    texts.push_back(out.str());
  }
  return texts;
}

}  // namespace labseq::bench
