// LCM log files (the lcm-logger format), read and written without trusting the file: every
// record's lengths are checked against the sync word, physical limits and the bytes that are
// left in the file before anything is allocated. A corrupt record is counted and skipped (the
// reader resynchronises on the next sync word); it never crashes the reader or ends it early.
// A channel name that is not printable ASCII marks a damaged record too.
//
// Record layout, big-endian: u32 sync 0xEDA1DA01, i64 event number, i64 timestamp (µs),
// i32 channel length, i32 data length, channel bytes, data bytes.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace glint::runtime {

struct LogRecord {
  int64_t event_number = 0;
  int64_t timestamp_us = 0;  // when the logger received it
  std::string channel;
  std::vector<uint8_t> data;
};

class LogReader {
 public:
  static constexpr int32_t kMaxChannelLength = 256;
  static constexpr int64_t kMaxDataBytes = int64_t{64} << 20;  // larger than any glint message

  explicit LogReader(const std::string& path);
  ~LogReader();
  LogReader(const LogReader&) = delete;
  LogReader& operator=(const LogReader&) = delete;

  bool good() const { return file_ != nullptr; }
  // The next intact record; false at the end of the file.
  bool next(LogRecord* record);
  int64_t corruptRecords() const { return corrupt_; }  // skipped regions
  int64_t bytesRead() const { return position_; }
  int64_t sizeBytes() const { return size_; }

 private:
  bool readHeaderAt(int64_t offset, LogRecord* record, int32_t* channel_length, int32_t* data_length);
  bool resync(int64_t from);

  std::FILE* file_ = nullptr;
  int64_t size_ = 0, position_ = 0, corrupt_ = 0;
};

class LogWriter {
 public:
  explicit LogWriter(const std::string& path);  // truncates
  ~LogWriter();
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  bool good() const { return file_ != nullptr && ok_; }
  // Writes one record with the next event number.
  void write(int64_t timestamp_us, const std::string& channel, const void* data, uint32_t size);
  int64_t events() const { return next_event_; }
  void flush();

 private:
  std::FILE* file_ = nullptr;
  int64_t next_event_ = 0;
  bool ok_ = true;
};

}  // namespace glint::runtime
