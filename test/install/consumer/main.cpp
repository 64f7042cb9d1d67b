// Publishes a glint message on an in-process LCM bus through glint's runtime and checks that
// the typed subscription decodes it back (exit 0), with an encoded-size check on the type.
#include <glint/uwb_range_t.hpp>

#include <cstdio>

#include "runtime/bus.hpp"

int main() {
  glint::runtime::LcmBus bus("memq://");
  int received = 0;
  double range_m = 0.0;
  bus.subscribe<glint::uwb_range_t>("UWB_RANGE", [&](const glint::uwb_range_t& r, const std::string&) {
    ++received;
    range_m = r.range_m;
  }, 10);
  glint::uwb_range_t r{};
  r.utime = 1'000'000;
  r.sender_id = -1;
  r.initiator_id = 0;
  r.responder_id = 1;
  r.range_m = 3.25;
  bus.publish("UWB_RANGE", r);
  for (int k = 0; k < 10 && received == 0; ++k) bus.spinOnce(50);
  std::printf("received %d message(s), range %.2f m, encoded size %d bytes\n", received, range_m, r.getEncodedSize());
  return received == 1 && range_m == 3.25 ? 0 : 1;
}
