// Reads an MCAP file with @mcap/core (an implementation not glint's) and prints what it found as
// one JSON object: the stream reader's pass over every record with CRCs checked, then the indexed
// reader's (summary, chunk indexes, message indexes) messages in log-time order.
// Usage: node read_mcap.mjs FILE.mcap
import { open } from "node:fs/promises";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { decompress } from "fzstd";

// zstd chunks (glint-export's default) through fzstd, a decoder that is not glint's either.
const decompressHandlers = {
  zstd: (buffer, decompressedSize) => {
    const out = decompress(buffer);
    if (BigInt(out.byteLength) !== decompressedSize) throw new Error("zstd chunk: wrong uncompressed size");
    return out;
  },
};

const path = process.argv[2];
const out = { stream: {}, indexed: {}, errors: [] };
const handle = await open(path, "r");
try {
  // 1. Every record, front to back, CRCs (chunks, data section, summary) validated.
  const stream = new McapStreamReader({ validateCrcs: true, decompressHandlers });
  const buffer = new Uint8Array(1 << 20);
  let position = 0;
  const opcodes = {};
  let streamMessages = 0;
  const done = () => stream.done();
  for (;;) {
    const { bytesRead } = await handle.read(buffer, 0, buffer.length, position);
    if (bytesRead === 0) break;
    position += bytesRead;
    stream.append(buffer.slice(0, bytesRead));
    for (let record; (record = stream.nextRecord()); ) {
      opcodes[record.type] = (opcodes[record.type] ?? 0) + 1;
      if (record.type === "Message") streamMessages++;
    }
  }
  out.stream = { done: done(), messages: streamMessages, records: opcodes };

  // 2. Through the index: the summary, then every message in log-time order.
  const size = BigInt((await handle.stat()).size);
  const readable = {
    size: async () => size,
    read: async (offset, length) => {
      const b = new Uint8Array(Number(length));
      await handle.read(b, 0, b.length, Number(offset));
      return b;
    },
  };
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  const schemasOk = [];
  for (const schema of reader.schemasById.values()) {
    try {
      const parsed = JSON.parse(new TextDecoder().decode(schema.data));
      schemasOk.push(schema.encoding === "jsonschema" && parsed.type === "object" ? schema.name : "BAD " + schema.name);
    } catch (e) {
      schemasOk.push("UNPARSABLE " + schema.name);
    }
  }
  const perTopic = {};
  const first = {};
  let last = -1n, monotone = true, messages = 0, badJson = 0;
  for await (const message of reader.readMessages({ validateCrcs: true })) {
    const topic = reader.channelsById.get(message.channelId).topic;
    perTopic[topic] = (perTopic[topic] ?? 0) + 1;
    if (!(topic in first)) first[topic] = { log_time: message.logTime.toString(), publish_time: message.publishTime.toString(), data: JSON.parse(new TextDecoder().decode(message.data)) };
    if (message.logTime < last) monotone = false;
    last = message.logTime;
    messages++;
    if (messages % 97 === 0) {  // a sample of the JSON payloads parses
      try { JSON.parse(new TextDecoder().decode(message.data)); } catch (e) { badJson++; }
    }
  }
  const stats = reader.statistics;
  out.indexed = {
    messages,
    per_topic: perTopic,
    first,
    monotone,
    bad_json: badJson,
    schemas: schemasOk,
    channels: reader.channelsById.size,
    chunk_indexes: reader.chunkIndexes.length,
    compression: [...new Set(reader.chunkIndexes.map((c) => c.compression))],
    statistics: stats && {
      message_count: Number(stats.messageCount),
      chunk_count: stats.chunkCount,
      channel_count: stats.channelCount,
      start_ns: stats.messageStartTime.toString(),
      end_ns: stats.messageEndTime.toString(),
    },
    library: reader.header.library,
    data_section_crc: reader.dataSectionCrc ?? null,
  };
} catch (e) {
  out.errors.push(String(e && e.stack ? e.stack : e));
} finally {
  await handle.close();
}
console.log(JSON.stringify(out));
