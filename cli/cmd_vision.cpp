// labseq teach / labseq vision: teach a device's model from one image, and show a technician what
// the vision engine sees in an image (similarity, regions, matched model) as PNGs.
#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <string>

#include "devices/vision/debug_pictures.hpp"
#include "devices/vision/engine.hpp"
#include "devices/vision/image_io.hpp"
#include "devices/vision/lab_data.hpp"
#include "devices/vision/model.hpp"
#include "devices/vision/sim_camera.hpp"
#include "cli/commands.hpp"

namespace labseq::cli {

namespace {

struct VisionOptions {
  std::string labels = "scripts/models/labels.txt";
  std::string models = "scripts/models";
};

std::optional<vision::LabData> loadLab(const VisionOptions& o, const char* who) {
  auto lab = vision::loadLabData(o.labels);
  if (!lab) {
    std::cerr << who << ": " << lab.error().message << '\n';
    return std::nullopt;
  }
  return std::move(*lab);
}

std::optional<vision::Illumination> illuminationFrom(const std::string& s) {
  for (auto l : {vision::Illumination::Overexposed, vision::Illumination::Normal, vision::Illumination::Dark, vision::Illumination::VeryDark})
    if (s == vision::toString(l)) return l;
  return std::nullopt;
}

// Where teach writes, and whether it may: an existing model (the shipped scripts/models/*.model
// among them) is only replaced with --force or when the user says yes at a terminal.
bool mayWrite(const std::string& path, bool force, std::string& why) {
  std::error_code ec;
  if (force || !std::filesystem::exists(path, ec)) return true;
  if (::isatty(0) && ::isatty(2)) {
    std::cerr << "labseq teach: " << path << " exists; replace it? [y/N] " << std::flush;
    std::string answer;
    std::getline(std::cin, answer);
    if (answer == "y" || answer == "Y" || answer == "yes") return true;
  }
  why = path + " exists and was not replaced; write elsewhere with --out FILE or --models DIR, or replace it with --force";
  return false;
}

}  // namespace

void addTeach(CLI::App& app, int& exitCode) {
  auto o = std::make_shared<VisionOptions>();
  auto device = std::make_shared<std::string>();
  auto image = std::make_shared<std::string>();
  auto slotColor = std::make_shared<std::string>();
  auto capColor = std::make_shared<std::string>();
  auto outFile = std::make_shared<std::string>();
  auto force = std::make_shared<bool>(false);
  CLI::App* sub = app.add_subcommand("teach", "Teach DEVICE's vision model from one training image (writes MODELS/DEVICE.model)");
  sub->add_option("device", *device, "The device")->required();
  sub->add_option("image", *image, "The training image (PNG)")->required();
  sub->add_option("--labels", o->labels, "The lab's colors and label layouts");
  sub->add_option("--models", o->models, "Where the models are written");
  sub->add_option("--out", *outFile, "Write the model to this file instead of MODELS/DEVICE.model");
  sub->add_flag("--force", *force, "Replace an existing model file (without it: asked at a terminal, refused otherwise)");
  sub->add_option("--slot-color", *slotColor, "A rack's slot marker color (slots, not model points)");
  sub->add_option("--cap-color", *capColor, "The color of a tube cap in a full slot");
  sub->callback([=, &exitCode] {
    exitCode = 1;
    auto lab = loadLab(*o, "labseq teach");
    if (!lab) return;
    auto colors = lab->colorSet();
    auto frame = vision::loadImage(*image);
    if (!colors || !frame) {
      std::cerr << "labseq teach: " << (!colors ? colors.error().message : frame.error().message) << '\n';
      return;
    }
    auto model = vision::teach(*frame, *colors, *device, {*slotColor, *capColor});
    if (!model) {
      std::cerr << "labseq teach: " << model.error().message << '\n';
      return;
    }
    const std::string path = outFile->empty() ? o->models + "/" + *device + ".model" : *outFile;
    std::error_code ec;
    const bool replacing = std::filesystem::exists(path, ec);
    std::string why;
    if (!mayWrite(path, *force, why)) {
      std::cerr << "labseq teach: " << why << '\n';
      return;
    }
    if (const auto parent = std::filesystem::path(path).parent_path(); !parent.empty()) std::filesystem::create_directories(parent, ec);
    if (auto st = vision::saveModel(*model, path); !st) {
      std::cerr << "labseq teach: " << st.error().message << '\n';
      return;
    }
    std::cout << "taught " << *device << ": " << model->points.size() << " points, " << model->slots.size() << " slots -> " << path
              << (replacing ? " (replaced the previous model)" : "") << "\n";
    exitCode = 0;
  });
}

void addVision(CLI::App& app, int& exitCode) {
  auto o = std::make_shared<VisionOptions>();
  auto image = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>("out/vision");
  auto simulate = std::make_shared<std::string>();
  auto light = std::make_shared<std::string>("normal");
  CLI::App* sub = app.add_subcommand("vision", "Show what the vision engine sees in IMAGE: similarity, regions and the matched model as PNGs");
  sub->add_option("image", *image, "The image (PNG); with --simulate, where the simulated image is written");
  sub->add_option("--out", *out, "Directory for the pictures (default out/vision)");
  sub->add_option("--labels", o->labels, "The lab's colors and label layouts");
  sub->add_option("--models", o->models, "The taught models");
  sub->add_option("--simulate", *simulate, "Render DEVICE with the simulated camera instead of reading an image");
  sub->add_option("--illumination", *light, "With --simulate: overexposed, normal, dark or very dark");
  sub->callback([=, &exitCode] {
    exitCode = 1;
    auto lab = loadLab(*o, "labseq vision");
    if (!lab) return;
    auto colors = lab->colorSet();
    if (!colors) {
      std::cerr << "labseq vision: " << colors.error().message << '\n';
      return;
    }
    vision::YuvFrame frame;
    if (!simulate->empty()) {
      const vision::DeviceLayout* dev = lab->device(*simulate);
      auto l = illuminationFrom(*light);
      if (!dev || !l) {
        std::cerr << "labseq vision: " << (!dev ? "no device '" + *simulate + "' in " + o->labels : "unknown illumination '" + *light + "'") << '\n';
        return;
      }
      vision::SimCamera cam(*lab, *dev);
      cam.setIllumination(*l);
      if (auto s = cam.grab(frame); !s) {
        std::cerr << "labseq vision: " << s.error().message << '\n';
        return;
      }
      if (!image->empty()) {
        std::filesystem::path parent = std::filesystem::path(*image).parent_path();
        if (std::error_code ec; !parent.empty() && (std::filesystem::create_directories(parent, ec), ec)) {
          std::cerr << "labseq vision: cannot make the folder " << parent.string() << " for the image: " << ec.message() << '\n';
          return;
        }
        if (auto s = vision::saveImage(frame, *image); !s) {
          std::cerr << "labseq vision: " << s.error().message << '\n';
          return;
        }
        std::cout << "wrote " << *image << '\n';
      }
    } else {
      auto loaded = vision::loadImage(*image);
      if (!loaded) {
        std::cerr << "labseq vision: " << loaded.error().message << '\n';
        return;
      }
      frame = std::move(*loaded);
    }
    vision::VisionEngine engine(*colors);
    if (auto s = engine.loadModels(o->models); !s) {
      std::cerr << "labseq vision: " << s.error().message << '\n';
      return;
    }
    auto written = vision::writeDebugPictures(engine, frame, *out, "vision");
    if (!written) {
      std::cerr << "labseq vision: " << written.error().message << '\n';
      return;
    }
    for (const auto& f : *written) std::cout << "wrote " << f << '\n';
    exitCode = 0;
  });
}

}  // namespace labseq::cli
