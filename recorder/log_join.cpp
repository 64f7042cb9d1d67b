#include "recorder/log_join.hpp"

#include <memory>
#include <queue>
#include <set>
#include <stdexcept>
#include <tuple>

#include "runtime/log_file.hpp"

namespace glint::recorder {

JoinCounts joinLogs(const std::vector<std::string>& inputs, const std::string& output) {
  JoinCounts counts;
  std::vector<std::unique_ptr<runtime::LogReader>> readers;
  std::vector<runtime::LogRecord> heads(inputs.size());
  for (const auto& path : inputs) {
    readers.push_back(std::make_unique<runtime::LogReader>(path));
    if (!readers.back()->good()) throw std::runtime_error("cannot read " + path);
  }
  runtime::LogWriter writer(output);
  if (!writer.good()) throw std::runtime_error("cannot write " + output);
  counts.read.assign(inputs.size(), 0);
  // Earliest timestamp first; among equal ones, the earlier input.
  using Entry = std::pair<int64_t, std::size_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> next;
  for (std::size_t k = 0; k < readers.size(); ++k)
    if (readers[k]->next(&heads[k])) next.push({heads[k].timestamp_us, k});
  // Records at the current timestamp already written: a later duplicate is left out.
  int64_t seen_at = INT64_MIN;
  std::set<std::pair<std::string, std::vector<uint8_t>>> seen;
  while (!next.empty()) {
    const std::size_t k = next.top().second;
    next.pop();
    runtime::LogRecord& r = heads[k];
    ++counts.read[k];
    if (r.timestamp_us != seen_at) {
      seen.clear();
      seen_at = r.timestamp_us;
    }
    if (seen.emplace(r.channel, r.data).second) {
      writer.write(r.timestamp_us, r.channel, r.data.data(), static_cast<uint32_t>(r.data.size()));
      ++counts.written;
    } else {
      ++counts.duplicates;
    }
    if (readers[k]->next(&heads[k])) next.push({heads[k].timestamp_us, k});
  }
  for (const auto& reader : readers) {
    counts.corrupt.push_back(reader->corruptRecords());
    counts.truncated_tail_bytes.push_back(reader->truncatedTailBytes());
  }
  if (!writer.sync()) throw std::runtime_error("cannot write " + output);
  return counts;
}

}  // namespace glint::recorder
