// LCM log files (the lcm-logger format), read and written without trusting the file: every
// record's lengths are checked against the sync word, physical limits and the bytes that are
// left in the file before anything is allocated. A corrupt record is counted and skipped (the
// reader resynchronises on the next sync word); it never crashes the reader or ends it early.
// A channel name that is not printable ASCII marks a damaged record too.
//
// A truncated tail is not corruption: a logger killed mid-write leaves its last record cut off
// (a header whose lengths run past the end of the file, or part of a header). When nothing after
// it looks like a record (no further sync word), those bytes are a truncated tail: reported on
// their own (truncatedTailBytes), not counted as a corrupt record. The same bytes followed by
// more records are corruption in the middle.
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
  // Bytes of a last record cut off at the end of the file (0: none); known once next() is false.
  int64_t truncatedTailBytes() const { return truncated_tail_bytes_; }
  int64_t bytesRead() const { return position_; }
  int64_t sizeBytes() const { return size_; }

 private:
  // False for a bad header; *cut_short: a plausible header whose record runs past the end.
  bool readHeaderAt(int64_t offset, LogRecord* record, int32_t* channel_length, int32_t* data_length,
                    bool* cut_short);
  // At the end of the file with fewer bytes than a header left: a cut-off header or garbage.
  void endWithPartialHeader();
  bool resync(int64_t from);

  std::FILE* file_ = nullptr;
  int64_t size_ = 0, position_ = 0, corrupt_ = 0, truncated_tail_bytes_ = 0;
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
  int64_t bytesWritten() const { return bytes_; }
  void flush();
  // flush() and fsync: the records are on the disk. False (and not good()) if either failed.
  bool sync();
  // errno of the first failure (open, write, flush, fsync), 0 while good().
  int error() const { return error_; }

 private:
  void fail();
  std::FILE* file_ = nullptr;
  int64_t next_event_ = 0, bytes_ = 0;
  bool ok_ = true;
  int error_ = 0;
};

}  // namespace glint::runtime
