// glint-uwb: the driver of one aircraft's Nooploop LinkTrack UWB module. Reads NodeFrame2/3 from
// a serial device, a pseudo-terminal or a capture file, publishes UWB_RANGE (the module's time on
// the bus clock, the node map's aircraft and tags) and reports the radio on STATUS_UWB_<I>.
#include "uwb/uwb_process.hpp"

int main(int argc, char** argv) {
  glint::uwb::UwbSettings settings;
  std::unique_ptr<glint::uwb::UwbProcess> uwb;
  return glint::runtime::processMain(
      "glint-uwb", argc, argv, [&](CLI::App& app) { glint::uwb::addUwbOptions(app, settings); },
      [&](glint::runtime::Process& process) { uwb = std::make_unique<glint::uwb::UwbProcess>(process, settings); });
}
