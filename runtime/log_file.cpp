#include "runtime/log_file.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>

namespace glint::runtime {
namespace {

constexpr uint32_t kSync = 0xEDA1DA01u;
constexpr int kHeaderBytes = 4 + 8 + 8 + 4 + 4;

uint64_t bigEndian(const uint8_t* p, int n) {
  uint64_t v = 0;
  for (int k = 0; k < n; ++k) v = (v << 8) | p[k];
  return v;
}

void putBigEndian(uint64_t v, int n, uint8_t* p) {
  for (int k = n - 1; k >= 0; --k) {
    p[k] = static_cast<uint8_t>(v & 0xFF);
    v >>= 8;
  }
}

}  // namespace

LogReader::LogReader(const std::string& path) : file_(std::fopen(path.c_str(), "rb")) {
  if (file_ == nullptr) return;
  if (std::fseek(file_, 0, SEEK_END) == 0) size_ = std::ftell(file_);
  std::fseek(file_, 0, SEEK_SET);
}

LogReader::~LogReader() {
  if (file_ != nullptr) std::fclose(file_);
}

bool LogReader::readHeaderAt(int64_t offset, LogRecord* record, int32_t* channel_length, int32_t* data_length,
                             bool* cut_short) {
  *cut_short = false;
  std::array<uint8_t, kHeaderBytes> h{};
  if (offset + kHeaderBytes > size_ || std::fseek(file_, offset, SEEK_SET) != 0 ||
      std::fread(h.data(), 1, h.size(), file_) != h.size())
    return false;
  if (bigEndian(h.data(), 4) != kSync) return false;
  record->event_number = static_cast<int64_t>(bigEndian(h.data() + 4, 8));
  record->timestamp_us = static_cast<int64_t>(bigEndian(h.data() + 12, 8));
  *channel_length = static_cast<int32_t>(bigEndian(h.data() + 20, 4));
  *data_length = static_cast<int32_t>(bigEndian(h.data() + 24, 4));
  const int64_t left = size_ - offset - kHeaderBytes;
  // Lengths are checked against the limits and the bytes present before anything is allocated.
  const bool plausible = *channel_length > 0 && *channel_length <= kMaxChannelLength && *data_length >= 0 &&
                         *data_length <= kMaxDataBytes;
  *cut_short = plausible && int64_t{*channel_length} + *data_length > left;
  return plausible && !*cut_short;
}

void LogReader::endWithPartialHeader() {
  const int64_t left = size_ - position_;
  if (left <= 0) return;
  // A cut-off header starts with (a prefix of) the sync word; anything else is damage.
  std::array<uint8_t, 4> s{};
  const size_t n = static_cast<size_t>(std::min<int64_t>(left, 4));
  bool sync_prefix = std::fseek(file_, position_, SEEK_SET) == 0 && std::fread(s.data(), 1, n, file_) == n;
  for (size_t k = 0; sync_prefix && k < n; ++k) sync_prefix = s[k] == static_cast<uint8_t>(kSync >> (24 - 8 * k));
  if (sync_prefix) truncated_tail_bytes_ = left;
  else ++corrupt_;
}

bool LogReader::resync(int64_t from) {
  // The next offset holding the sync word, byte by byte (rare: only after corruption).
  std::array<uint8_t, 4096> buf{};
  for (int64_t at = from; at + 4 <= size_;) {
    if (std::fseek(file_, at, SEEK_SET) != 0) return false;
    const size_t n = std::fread(buf.data(), 1, buf.size(), file_);
    if (n < 4) return false;
    for (size_t k = 0; k + 4 <= n; ++k) {
      if (bigEndian(buf.data() + k, 4) == kSync) {
        position_ = at + static_cast<int64_t>(k);
        return true;
      }
    }
    at += static_cast<int64_t>(n) - 3;
  }
  return false;
}

bool LogReader::next(LogRecord* record) {
  if (file_ == nullptr) return false;
  while (position_ + kHeaderBytes <= size_) {
    int32_t channel_length = 0, data_length = 0;
    bool cut_short = false;
    if (!readHeaderAt(position_, record, &channel_length, &data_length, &cut_short)) {
      const int64_t at = position_;
      if (resync(position_ + 1)) {
        ++corrupt_;
        continue;
      }
      // Nothing after it: a record cut off at the end (the logger stopped mid-write), or damage.
      if (cut_short) truncated_tail_bytes_ = size_ - at;
      else ++corrupt_;
      break;
    }
    record->channel.resize(static_cast<size_t>(channel_length));
    record->data.resize(static_cast<size_t>(data_length));
    if (std::fread(record->channel.data(), 1, record->channel.size(), file_) != record->channel.size() ||
        std::fread(record->data.data(), 1, record->data.size(), file_) != record->data.size()) {
      ++corrupt_;
      break;
    }
    // A channel name is printable ASCII (LCM's channels, and what a report can print); anything
    // else is a damaged header whose lengths cannot be trusted either.
    bool printable = true;
    for (const char c : record->channel) printable = printable && c > ' ' && c < 0x7F;
    if (!printable) {
      ++corrupt_;
      if (!resync(position_ + 1)) break;
      continue;
    }
    position_ += kHeaderBytes + channel_length + data_length;
    return true;
  }
  if (position_ + kHeaderBytes > size_) endWithPartialHeader();
  position_ = size_;
  return false;
}

LogWriter::LogWriter(const std::string& path) : file_(std::fopen(path.c_str(), "wb")) {
  if (file_ == nullptr) error_ = errno;
}

LogWriter::~LogWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

void LogWriter::fail() {
  if (ok_) error_ = errno != 0 ? errno : EIO;
  ok_ = false;
}

void LogWriter::flush() {
  if (file_ != nullptr && std::fflush(file_) != 0) fail();
}

bool LogWriter::sync() {
  if (file_ == nullptr) return false;
  flush();
  if (ok_ && ::fsync(::fileno(file_)) != 0) fail();
  return ok_;
}

void LogWriter::write(int64_t timestamp_us, const std::string& channel, const void* data, uint32_t size) {
  if (file_ == nullptr || !ok_) return;
  std::array<uint8_t, kHeaderBytes> h{};
  putBigEndian(kSync, 4, h.data());
  putBigEndian(static_cast<uint64_t>(next_event_++), 8, h.data() + 4);
  putBigEndian(static_cast<uint64_t>(timestamp_us), 8, h.data() + 12);
  putBigEndian(channel.size(), 4, h.data() + 20);
  putBigEndian(size, 4, h.data() + 24);
  errno = 0;
  const bool written = std::fwrite(h.data(), 1, h.size(), file_) == h.size() &&
                       std::fwrite(channel.data(), 1, channel.size(), file_) == channel.size() &&
                       (size == 0 || std::fwrite(data, 1, size, file_) == size);
  if (!written) return fail();
  bytes_ += static_cast<int64_t>(h.size() + channel.size() + size);
}

}  // namespace glint::runtime
