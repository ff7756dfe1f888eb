#include "devices/vision/model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace labseq::vision {

namespace {

// Rack order: row by row (y, with half a slot diameter of tolerance), then x.
void sortRowMajor(std::vector<ModelPoint>& slots) {
  std::sort(slots.begin(), slots.end(), [](const ModelPoint& a, const ModelPoint& b) {
    const double tol = 0.5 * std::sqrt(std::max(a.area, b.area));
    if (std::abs(a.y - b.y) > tol) {
      return a.y < b.y;
    }
    return a.x < b.x;
  });
}

std::string fixed(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

}  // namespace

Result<Model> teach(const YuvFrame& image, const ColorSet& colors, std::string_view device,
                    const TeachOptions& options, const RegionParams& regionParams) {
  if (device.empty()) {
    return Error{ErrorCode::Invalid, "teach: a model needs a device name"};
  }
  for (const std::string* c : {&options.slotColor, &options.capColor}) {
    if (!c->empty() && colors.find(*c) < 0) {
      return Error{ErrorCode::Invalid, "teach " + std::string(device) + ": slot/cap color '" + *c + "' is not in the color set"};
    }
  }
  RegionFinder finder(colors, regionParams);
  std::vector<Region> regions;
  if (Result<> s = finder.find(image, regions); !s) {
    return Error{s.error().code, "teach " + std::string(device) + ": " + s.error().message};
  }
  Model m;
  m.device = std::string(device);
  m.width = image.width();
  m.height = image.height();
  m.slotColor = options.slotColor;
  m.capColor = options.capColor;
  for (const Region& r : regions) {
    const std::string& name = colors.color(r.color).name;
    ModelPoint p{name, r.x, r.y, r.area};
    (name == options.slotColor || name == options.capColor ? m.slots : m.points).push_back(p);
  }
  if (m.points.size() < 2) {
    return Error{ErrorCode::NotFound, "teach " + m.device + ": the image shows " + std::to_string(m.points.size()) +
                 " labelled region(s); a model needs at least 2"};
  }
  std::sort(m.points.begin(), m.points.end(), [](const ModelPoint& a, const ModelPoint& b) {
    return a.color != b.color ? a.color < b.color : a.x < b.x;
  });
  sortRowMajor(m.slots);
  return m;
}

Result<Model> teachToFile(const YuvFrame& image, const ColorSet& colors, std::string_view device,
                          const std::string& directory, const TeachOptions& options,
                          const RegionParams& regions) {
  Result<Model> m = teach(image, colors, device, options, regions);
  if (!m) {
    return m;
  }
  if (Result<> s = saveModel(*m, directory + "/" + m->device + ".model"); !s) {
    return s.error();
  }
  return m;
}

std::string formatModel(const Model& m) {
  std::string out = "# labseq vision model: colors and centres of gravity (luma pixels) from one training image\n";
  out += "model " + m.device + "\n";
  out += "image " + std::to_string(m.width) + " " + std::to_string(m.height) + "\n";
  for (const auto& p : m.points) {
    out += "point " + p.color + " " + fixed(p.x) + " " + fixed(p.y) + " " + fixed(p.area) + "\n";
  }
  if (m.lseLimit > 0.0) {
    out += "lselimit " + fixed(m.lseLimit) + "\n";
  }
  if (!m.slotColor.empty()) {
    out += "slotcolor " + m.slotColor + "\n";
  }
  if (!m.capColor.empty()) {
    out += "capcolor " + m.capColor + "\n";
  }
  for (const auto& p : m.slots) {
    out += "slot " + fixed(p.x) + " " + fixed(p.y) + " " + fixed(p.area) + "\n";
  }
  return out;
}

Result<Model> parseModel(std::string_view text, std::string_view origin) {
  Model m;
  std::istringstream in{std::string(text)};
  std::string raw;
  int line = 0;
  const auto fail = [&](const std::string& what) {
    return Error{ErrorCode::Invalid, std::string(origin) + ":" + std::to_string(line) + ": " + what};
  };
  while (std::getline(in, raw)) {
    ++line;
    if (const auto hash = raw.find('#'); hash != std::string::npos) {
      raw.erase(hash);
    }
    std::istringstream words(raw);
    std::string key;
    if (!(words >> key)) {
      continue;
    }
    std::string extra;
    bool ok = true;
    if (key == "model") {
      ok = static_cast<bool>(words >> m.device);
    } else if (key == "image") {
      ok = static_cast<bool>(words >> m.width >> m.height) && m.width > 0 && m.height > 0;
    } else if (key == "point") {
      ModelPoint p;
      ok = static_cast<bool>(words >> p.color >> p.x >> p.y >> p.area);
      m.points.push_back(p);
    } else if (key == "slot") {
      ModelPoint p;
      ok = static_cast<bool>(words >> p.x >> p.y >> p.area);
      m.slots.push_back(p);
    } else if (key == "lselimit") {
      ok = static_cast<bool>(words >> m.lseLimit) && m.lseLimit > 0.0;
    } else if (key == "slotcolor") {
      ok = static_cast<bool>(words >> m.slotColor);
    } else if (key == "capcolor") {
      ok = static_cast<bool>(words >> m.capColor);
    } else {
      return fail("unknown key '" + key + "'");
    }
    if (!ok || (words >> extra)) {
      return fail("malformed '" + key + "' line");
    }
  }
  if (m.device.empty() || m.width == 0) {
    return fail("a model needs 'model NAME' and 'image W H'");
  }
  if (m.points.size() < 2) {
    return fail("model " + m.device + " has " + std::to_string(m.points.size()) + " point(s); needs at least 2");
  }
  return m;
}

Result<> saveModel(const Model& model, const std::string& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << formatModel(model);
  if (!out) {
    return Error{ErrorCode::Io, "cannot write model file " + path};
  }
  return {};
}

Result<Model> loadModel(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return Error{ErrorCode::Io, "cannot read model file " + path};
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return parseModel(ss.str(), path);
}

Result<std::vector<Model>> loadModels(const std::string& directory) {
  std::error_code ec;
  std::vector<std::string> paths;
  for (const auto& e : std::filesystem::directory_iterator(directory, ec)) {
    if (e.path().extension() == ".model") {
      paths.push_back(e.path().string());
    }
  }
  if (ec) {
    return Error{ErrorCode::Io, "cannot list model directory " + directory + ": " + ec.message()};
  }
  std::sort(paths.begin(), paths.end());
  std::vector<Model> models;
  for (const auto& p : paths) {
    Result<Model> m = loadModel(p);
    if (!m) {
      return m.error();
    }
    models.push_back(std::move(*m));
  }
  return models;
}

}  // namespace labseq::vision
