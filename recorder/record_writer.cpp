#include "recorder/record_writer.hpp"

#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace glint::recorder {

namespace {

constexpr int64_t kRecordOverheadBytes = 64;  // the queue's own cost per message, roughly

std::string describeErrno(int error) {
  if (error == ENOSPC) return "disk full (" + std::string(std::strerror(error)) + ")";
  return error != 0 ? std::string(std::strerror(error)) : std::string("write failed");
}

}  // namespace

std::string RecordWriter::filePath(const std::string& path, int k) {
  if (k == 0) return path;
  const std::filesystem::path p(path);
  char suffix[16];
  std::snprintf(suffix, sizeof(suffix), ".%04d", k);
  return (p.parent_path() / (p.stem().string() + suffix + p.extension().string())).string();
}

RecordWriter::RecordWriter(RecorderConfig config) : cfg_(std::move(config)) {
  if (cfg_.path.empty()) throw std::runtime_error("no output file");
  if (cfg_.max_queue_bytes <= 0) throw std::runtime_error("the queue needs room");
  std::string why;
  if (!openFile(0, &why)) throw std::runtime_error("cannot record to " + cfg_.path + ": " + why);
  thread_ = std::thread([this] { writerLoop(); });
}

RecordWriter::~RecordWriter() { stop(); }

bool RecordWriter::openFile(int k, std::string* why) {
  const std::string path = filePath(cfg_.path, k);
  auto writer = std::make_unique<runtime::LogWriter>(path);
  if (!writer->good()) {
    *why = describeErrno(writer->error()) + " opening " + path;
    return false;
  }
  writer_ = std::move(writer);
  file_index_ = k;
  file_first_utime_ = -1;
  std::lock_guard<std::mutex> lock(mutex_);
  files_.push_back(path);
  counts_.files = static_cast<int64_t>(files_.size());
  return true;
}

bool RecordWriter::closeFile(std::string* why) {
  if (!writer_) return true;
  const bool ok = writer_->sync();
  const int error = writer_->error();
  closed_bytes_ += writer_->bytesWritten();
  const std::string path = filePath(cfg_.path, file_index_);
  writer_.reset();
  if (!ok) *why = describeErrno(error) + " closing " + path;
  return ok;
}

void RecordWriter::push(int64_t recv_utime, const std::string& channel, const void* data, uint32_t size) {
  const int64_t cost = static_cast<int64_t>(size + channel.size()) + kRecordOverheadBytes;
  bool wake = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++counts_.received;
    if (stopped_ || stopping_) {
      ++counts_.dropped_stopped;
      return;
    }
    if (counts_.queued_bytes + cost > cfg_.max_queue_bytes) {
      ++counts_.dropped_queue_full;
      return;
    }
    const auto* bytes = static_cast<const uint8_t*>(data);
    queue_.push_back(Record{recv_utime, channel, std::vector<uint8_t>(bytes, bytes + size)});
    wake = queue_.size() == 1;
    ++counts_.queued;
    counts_.queued_bytes += cost;
    counts_.queue_peak_bytes = std::max(counts_.queue_peak_bytes, counts_.queued_bytes);
  }
  if (wake) wake_.notify_one();
}

void RecordWriter::failLocked(const std::string& why, int64_t lost) {
  stopped_ = true;
  why_ = why;
  counts_.dropped_stopped += lost + static_cast<int64_t>(queue_.size());
  queue_.clear();
  counts_.queued = counts_.queued_bytes = 0;
}

void RecordWriter::writerLoop() {
  std::deque<Record> batch;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return !queue_.empty() || stopping_; });
      if (queue_.empty()) break;  // stopping, everything written
      batch.swap(queue_);
      counts_.queued = counts_.queued_bytes = 0;
    }
    int64_t pending = 0;  // written since the last successful flush
    std::size_t done = 0;
    std::string failure;
    for (const Record& r : batch) {
      const int64_t size = static_cast<int64_t>(28 + r.channel.size() + r.data.size());
      const bool by_size = cfg_.max_file_bytes > 0 && writer_->events() > 0 &&
                           writer_->bytesWritten() + size > cfg_.max_file_bytes;
      const bool by_time = cfg_.max_file_s > 0 && file_first_utime_ >= 0 &&
                           static_cast<double>(r.utime - file_first_utime_) >= cfg_.max_file_s * 1e6;
      if (by_size || by_time) {
        const int next = file_index_ + 1;
        if (!closeFile(&failure)) break;
        {
          std::lock_guard<std::mutex> lock(mutex_);
          counts_.recorded += pending;
          counts_.bytes = closed_bytes_;
        }
        pending = 0;
        if (!openFile(next, &failure)) break;
      }
      if (file_first_utime_ < 0) file_first_utime_ = r.utime;
      writer_->write(r.utime, r.channel, r.data.data(), static_cast<uint32_t>(r.data.size()));
      if (!writer_->good()) {
        failure = describeErrno(writer_->error()) + " writing " + filePath(cfg_.path, file_index_);
        break;
      }
      ++pending;
      ++done;
    }
    if (failure.empty()) {
      writer_->flush();
      if (!writer_->good()) failure = describeErrno(writer_->error()) + " writing " + filePath(cfg_.path, file_index_);
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (!failure.empty()) {
      // What the failed flush carried and what the batch still held are not on the file.
      failLocked(failure, pending + static_cast<int64_t>(batch.size() - done));
      writer_.reset();
      batch.clear();
      return;
    }
    counts_.recorded += pending;
    counts_.bytes = closed_bytes_ + writer_->bytesWritten();
    batch.clear();
  }
  std::string failure;
  const bool closed = closeFile(&failure);
  std::lock_guard<std::mutex> lock(mutex_);
  counts_.bytes = closed_bytes_;
  stopped_ = true;
  if (!closed) why_ = failure;  // the records were flushed (and counted), but fsync failed
}

void RecordWriter::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_one();
  if (thread_.joinable()) thread_.join();
}

RecorderCounts RecordWriter::counts() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return counts_;
}

bool RecordWriter::recording() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return !stopped_ && !stopping_;
}

std::string RecordWriter::stoppedWhy() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return why_;
}

std::vector<std::string> RecordWriter::files() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return files_;
}

}  // namespace glint::recorder
