// An MCAP file writer, written from the MCAP specification (mcap.dev/spec, major version 0):
// magic, Header, a data section of Chunks (zstd-compressed or not) each followed by its Message
// Index records,
// Data End with the data section's CRC32, a summary section (Schemas, Channels, Statistics,
// Chunk Indexes, grouped by opcode), Summary Offset records, the Footer with the summary CRC32,
// and the magic again. Plain C++ (zlib's CRC32, libzstd), no LCM.
#pragma once

#include <cstdint>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace glint::exporter {

class McapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct McapCounts {
  uint64_t messages = 0;
  uint32_t chunks = 0;
  uint64_t bytes = 0;  // the file's size once closed
};

enum class McapCompression { kNone, kZstd };

class McapWriter {
 public:
  // Throws McapError when the file cannot be created. chunk_bytes: a chunk is closed once its
  // records reach this size.
  explicit McapWriter(const std::string& path, std::string profile = "", std::string library = "glint",
                      std::size_t chunk_bytes = 1 << 20, McapCompression compression = McapCompression::kZstd);
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // Ids from 1 (a schema id of 0 means none).
  uint16_t addSchema(const std::string& name, const std::string& encoding, const std::string& data);
  uint16_t addChannel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                      const std::map<std::string, std::string>& metadata = {});
  // Times in ns since the epoch the file's user knows (glint: message time).
  void write(uint16_t channel_id, uint32_t sequence, uint64_t log_time_ns, uint64_t publish_time_ns,
             const std::string& data);
  // Writes the rest of the file; throws McapError on a write error. The destructor closes too
  // (without throwing).
  void close();
  const McapCounts& counts() const { return counts_; }

 private:
  struct Schema {
    std::string name, encoding, data;
    bool in_chunk = false;  // written into the data section already
  };
  struct Channel {
    uint16_t schema_id;
    std::string topic, encoding;
    std::map<std::string, std::string> metadata;
    bool in_chunk = false;
  };
  struct ChunkIndex {
    uint64_t start_ns, end_ns, offset, length, index_length, size, compressed_size;
    std::map<uint16_t, uint64_t> index_offsets;
  };
  void flushChunk();
  void emit(const std::string& bytes);  // to the file, through the data or summary CRC
  static std::string schemaRecord(uint16_t id, const Schema& s);
  static std::string channelRecord(uint16_t id, const Channel& c);

  std::ofstream file_;
  std::size_t chunk_bytes_;
  McapCompression compression_;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  // The open chunk: its records, its time span, and per channel (log time, offset) pairs.
  std::string chunk_;
  uint64_t chunk_start_ns_ = 0, chunk_end_ns_ = 0;
  bool chunk_has_messages_ = false;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;
  std::vector<ChunkIndex> chunk_indexes_;
  std::map<uint16_t, uint64_t> channel_counts_;
  uint64_t start_ns_ = 0, end_ns_ = 0;
  uint64_t offset_ = 0;  // bytes written so far
  unsigned long crc_ = 0;
  bool closed_ = false;
  McapCounts counts_;
};

}  // namespace glint::exporter
