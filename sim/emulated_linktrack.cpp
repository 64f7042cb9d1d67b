#include "sim/emulated_linktrack.hpp"

#include <stdexcept>

namespace glint::sim {

linktrack::LinkTrackFrame linktrackFrame(const RangeEvent& r, int own, const LinkTrackRadioModel& model) {
  if (own != r.id_a && own != r.id_b) throw std::invalid_argument("linktrackFrame: the module is not an end of the exchange");
  const int other = own == r.id_a ? r.id_b : r.id_a;
  if (own < 0 || own > 255 || other < 0 || other > 255) throw std::invalid_argument("linktrackFrame: ids are one byte");
  linktrack::LinkTrackFrame f;
  f.type = linktrack::FrameType::kNodeFrame2;
  f.role = linktrack::role::kTag;
  f.id = static_cast<uint8_t>(own);
  f.system_time_ms = linktrackSystemTimeMs(r.utime);
  f.local_time_ms = f.system_time_ms;
  f.supply_voltage_v = model.supply_voltage_v;
  linktrack::LinkTrackNode node;
  node.role = linktrack::role::kTag;
  node.id = static_cast<uint8_t>(other);
  node.distance_m = r.range_m;
  node.rx_rssi_dbm = model.rx_rssi_dbm;
  node.fp_rssi_dbm = model.fp_rssi_dbm - (r.nlos ? model.nlos_fp_drop_db : 0.0);
  node.system_time_ms = f.system_time_ms;
  f.nodes.push_back(node);
  return f;
}

std::string linktrackPtyFile(const std::string& dir, int id) {
  return dir + "/linktrack_" + std::to_string(id) + ".pty";
}

EmulatedLinkTrack::EmulatedLinkTrack(int id, std::size_t max_queued_bytes, LinkTrackRadioModel model)
    : id_(id), max_queued_(max_queued_bytes), model_(model) {}

bool EmulatedLinkTrack::onRange(const RangeEvent& r) {
  if (r.id_a != id_ && r.id_b != id_) return false;
  const std::vector<uint8_t> bytes = linktrack::encodeNodeFrame2(linktrackFrame(r, id_, model_));
  ++counters_.frames;
  if (queue_.size() + bytes.size() > max_queued_) {
    ++counters_.dropped;
    return true;
  }
  queue_.insert(queue_.end(), bytes.begin(), bytes.end());
  frame_ends_.push_back(bytes.size());
  return true;
}

void EmulatedLinkTrack::consumed(std::size_t n) {
  if (n > queue_.size()) throw std::invalid_argument("EmulatedLinkTrack::consumed: more than queued");
  queue_.erase(queue_.begin(), queue_.begin() + static_cast<std::ptrdiff_t>(n));
  counters_.bytes_written += n;
  front_done_ += n;
  while (!frame_ends_.empty() && front_done_ >= frame_ends_.front()) {
    front_done_ -= frame_ends_.front();
    frame_ends_.pop_front();
    ++counters_.frames_written;
  }
}

}  // namespace glint::sim
