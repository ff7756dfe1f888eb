#include "devices/lab/sim_lab_devices.hpp"

#include "devices/common/copy_text.hpp"

namespace labseq::lab {

bool SimLabDevices::post(robot::DeviceReport r, std::string_view contents) {
  copyText(contents, r.contents, sizeof r.contents);
  return queue_.push(r);
}

bool SimLabDevices::reportHeld(int device, std::string_view contents) {
  robot::DeviceReport r;
  r.device = device;
  r.tube = robot::DeviceReport::Tube::InGripper;
  return post(r, contents);
}

bool SimLabDevices::reportAtPlace(int device, int place, std::string_view contents) {
  robot::DeviceReport r;
  r.device = device;
  r.tube = robot::DeviceReport::Tube::AtPlace;
  r.place = place;
  return post(r, contents);
}

}  // namespace labseq::lab
