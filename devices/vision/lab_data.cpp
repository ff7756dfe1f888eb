#include "devices/vision/lab_data.hpp"

#include <fstream>
#include <sstream>

#include "devices/common/units.hpp"

namespace labseq::vision {

namespace {

using units::Dimension;

class Parser {
 public:
  Parser(std::string_view origin) : origin_(origin) {}

  // The message, and why the last number of the statement was refused if one was.
  Error error(const std::string& what) const {
    return Error{ErrorCode::Invalid, origin_ + ":" + std::to_string(line_) + ": " + what + (badNumber_.empty() ? "" : ": " + badNumber_)};
  }

  Result<LabData> run(std::string_view text) {
    std::istringstream in{std::string(text)};
    std::string raw;
    DeviceLayout* dev = nullptr;
    while (std::getline(in, raw)) {
      ++line_;
      if (const auto hash = raw.find('#'); hash != std::string::npos) {
        raw.erase(hash);
      }
      std::istringstream words(raw);
      std::vector<std::string> t;
      for (std::string w; words >> w;) {
        t.push_back(w);
      }
      if (t.empty()) {
        continue;
      }
      badNumber_.clear();
      if (Result<> s = statement(t, dev); !s) {
        return s.error();
      }
    }
    if (dev != nullptr) {
      return error("device '" + dev->name + "' has no 'end'");
    }
    return data_;
  }

 private:
  // A length or an angle in any unit of the table ("12.5mm", "1.25cm", "215deg"); a plain number
  // only where none is wanted (Dimension::None).
  bool number(std::string_view token, Dimension want, double& out) {
    std::string why;
    if (units::parse(token, want, units::Plain::Refused, out, why)) {
      return true;
    }
    badNumber_ = "'" + std::string(token) + "': " + why;
    return false;
  }

  Result<> statement(const std::vector<std::string>& t, DeviceLayout*& dev) {
    const std::string& cmd = t[0];
    if (cmd == "color") {
      double a = 0.0;
      if (t.size() != 3 || !number(t[2], Dimension::Angle, a)) {
        return error("expected 'color NAME ANGLEdeg'");
      }
      if (data_.colorAngle(t[1])) {
        return error("color '" + t[1] + "' defined twice");
      }
      data_.colors.push_back(Color{t[1], a});
      return {};
    }
    if (cmd == "similarity") {
      return similarity(t);
    }
    if (cmd == "device") {
      if (dev != nullptr || t.size() != 2) {
        return error(dev ? "device '" + dev->name + "' not closed with 'end'" : "expected 'device NAME'");
      }
      if (data_.device(t[1]) != nullptr) {
        return error("device '" + t[1] + "' defined twice");
      }
      data_.devices.push_back(DeviceLayout{t[1], {}, {}, {}, {}});
      dev = &data_.devices.back();
      return {};
    }
    if (dev == nullptr) {
      return error("'" + cmd + "' outside a device block");
    }
    if (cmd == "end") {
      dev = nullptr;
      return {};
    }
    if (cmd == "slotcolor" || cmd == "capcolor") {
      if (t.size() != 2 || !data_.colorAngle(t[1])) {
        return error("expected '" + cmd + " COLOR' with a declared color");
      }
      (cmd == "slotcolor" ? dev->slotColor : dev->capColor) = t[1];
      return {};
    }
    if (cmd == "slot") {
      SlotDef slot;
      if (t.size() != 4 || !number(t[1], Dimension::Length, slot.x) || !number(t[2], Dimension::Length, slot.y) ||
          !number(t[3], Dimension::Length, slot.radius) || slot.radius <= 0.0) {
        return error("expected 'slot Xmm Ymm RADIUSmm'");
      }
      dev->slots.push_back(slot);
      return {};
    }
    if (cmd == "disc" || cmd == "rect") {
      return label(t, *dev);
    }
    return error("unknown statement '" + cmd + "'");
  }

  // `similarity maxima [f=F]` or `similarity fixed RXMAX RYMAX [f=F]` (U/V units, plain numbers).
  Result<> similarity(const std::vector<std::string>& t) {
    const char* usage = "expected 'similarity maxima [f=F]' or 'similarity fixed RXMAX RYMAX [f=F]'";
    if (seenSimilarity_) {
      return error("'similarity' given twice");
    }
    seenSimilarity_ = true;
    SimilarityParams& p = data_.similarity;
    std::size_t next = 2;
    if (t.size() >= 2 && t[1] == "maxima") {
      p.normalisation = Normalisation::ImageMaxima;
    } else if (t.size() >= 4 && t[1] == "fixed") {
      p.normalisation = Normalisation::Fixed;
      if (!number(t[2], Dimension::None, p.rxMax) || !number(t[3], Dimension::None, p.ryMax) || p.rxMax <= 0.0 ||
          p.ryMax <= 0.0) {
        return error(std::string(usage) + " (RXMAX, RYMAX > 0)");
      }
      next = 4;
    } else {
      return error(usage);
    }
    for (std::size_t i = next; i < t.size(); ++i) {
      if (t[i].rfind("f=", 0) != 0 || !number(std::string_view(t[i]).substr(2), Dimension::None, p.f) || p.f <= 0.0) {
        return error(std::string(usage) + " (f > 0)");
      }
    }
    return {};
  }

  Result<> label(const std::vector<std::string>& t, DeviceLayout& dev) {
    LabelShape l;
    const bool disc = t[0] == "disc";
    const std::size_t fixed = disc ? 5 : 7;
    if (t.size() < fixed || !data_.colorAngle(t[1])) {
      return error(disc ? "expected 'disc COLOR Xmm Ymm RADIUSmm [z=..mm] [sat=..] [luma=..]' with a declared color"
                        : "expected 'rect COLOR Xmm Ymm WIDTHmm LENGTHmm ANGLEdeg [z=..mm] [sat=..] [luma=..]'");
    }
    l.kind = disc ? LabelShape::Kind::Disc : LabelShape::Kind::Rect;
    l.color = t[1];
    double a = 0.0;
    double b = 0.0;
    const bool geometry =
        number(t[2], Dimension::Length, l.x) && number(t[3], Dimension::Length, l.y) && number(t[4], Dimension::Length, a) &&
        (disc ? (b = a, true) : number(t[5], Dimension::Length, b) && number(t[6], Dimension::Angle, l.angle));
    if (!geometry || a <= 0.0 || b <= 0.0) {
      return error("bad label geometry (lengths and angles need a unit, sizes > 0)");
    }
    l.radius = a;
    l.width = a;
    l.length = b;
    for (std::size_t i = fixed; i < t.size(); ++i) {
      const auto eq = t[i].find('=');
      const std::string key = t[i].substr(0, eq);
      const std::string_view val = eq == std::string::npos ? std::string_view{} : std::string_view(t[i]).substr(eq + 1);
      double v = 0.0;
      if ((key != "z" && key != "sat" && key != "luma") || !number(val, key == "z" ? Dimension::Length : Dimension::None, v)) {
        return error("bad label option '" + t[i] + "' (z=..mm, sat=.., luma=..)");
      }
      (key == "z" ? l.z : key == "sat" ? l.saturation : l.luma) = v;
    }
    dev.labels.push_back(l);
    return {};
  }

  std::string origin_;
  int line_ = 0;
  std::string badNumber_;  // why the statement's last refused number was refused
  bool seenSimilarity_ = false;
  LabData data_;
};

}  // namespace

const DeviceLayout* LabData::device(std::string_view name) const {
  for (const auto& d : devices) {
    if (d.name == name) {
      return &d;
    }
  }
  return nullptr;
}

std::optional<double> LabData::colorAngle(std::string_view name) const {
  for (const auto& c : colors) {
    if (c.name == name) {
      return c.angle;
    }
  }
  return std::nullopt;
}

Result<ColorSet> LabData::colorSet(SimilarityParams params) const {
  ColorSet set(params);
  for (const auto& c : colors) {
    if (Result<> s = set.add(c); !s) {
      return s.error();
    }
  }
  return set;
}

Result<LabData> parseLabData(std::string_view text, std::string_view origin) { return Parser(origin).run(text); }

Result<LabData> loadLabData(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    return Error{ErrorCode::Io, "cannot read label file " + path};
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return parseLabData(ss.str(), path);
}

}  // namespace labseq::vision
