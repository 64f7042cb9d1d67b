#!/usr/bin/env node
// The other end of glint's MAVLink conformance tests (test/autopilot/conformance): a codec that is
// not ours (node-mavlink, a test-time tool installed by scripts/setup, never vendored) decodes our
// frames and encodes its own. One line in, one JSON line out, in order, so the C++ side can batch
// every case into one run.
//
//   node mavlink_peer.mjs decode [--key HEX64]   stdin: one hex frame a line
//   node mavlink_peer.mjs encode                 stdin: one JSON message a line
//   node mavlink_peer.mjs layout                 stdin: one message name a line
//
// Field names are MAVLink's (common.xml, snake_case): node-mavlink's field table carries them as
// `source` beside its camelCase property `name` (COMMAND_LONG's param1 is `_param1` there, so a
// case conversion would not do). uint64/int64 travel as decimal strings, char[] as a string whose
// code points are the bytes (latin-1), floats as JSON numbers (a float32 widened to a double is
// printed exactly enough to round-trip).
import { createInterface } from 'node:readline'
import {
  minimal, common,
  MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV1, MavLinkProtocolV2, MavLinkPacketSignature,
} from 'node-mavlink'

const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY }
const BY_NAME = new Map(Object.values(REGISTRY).map(clazz => [clazz.MSG_NAME, clazz]))

const is64 = type => type.startsWith('uint64_t') || type.startsWith('int64_t')

function fieldToJson(field, value) {
  if (field.type === 'char[]') return value
  if (Array.isArray(value)) return value.map(v => (typeof v === 'bigint' ? v.toString() : v))
  if (typeof value === 'bigint') return value.toString()
  return value
}

function fieldFromJson(field, value) {
  const scalar = field.type.replace('[]', '')
  const one = v => (is64(scalar) ? BigInt(v ?? 0) : Number(v ?? 0))
  if (field.type === 'char[]') return value ?? ''
  if (field.length > 0) {
    const items = Array.isArray(value) ? value : []
    return Array.from({ length: field.length }, (_, k) => one(items[k]))
  }
  return one(value)
}

function hexKey(text) {
  if (!/^[0-9a-fA-F]{64}$/.test(text ?? '')) throw new Error('a signing key is 64 hex digits')
  return Buffer.from(text, 'hex')
}

// Runs one frame through node-mavlink's own stream splitter (CRC check) and parser.
async function parseOne(frame) {
  const splitter = new MavLinkPacketSplitter()
  const parser = splitter.pipe(new MavLinkPacketParser())
  splitter.end(frame)
  const packets = []
  for await (const packet of parser) packets.push(packet)
  return { packets, invalid: splitter.invalidPackages, unknown: splitter.unknownPackagesCount }
}

async function decodeLine(line, key) {
  const { packets, invalid, unknown } = await parseOne(Buffer.from(line, 'hex'))
  if (packets.length !== 1) return { error: `${packets.length} frames (crc errors ${invalid}, unknown ${unknown})` }
  const packet = packets[0]
  const clazz = REGISTRY[packet.header.msgid]
  if (!clazz) return { error: `no definition for msgid ${packet.header.msgid}` }
  const data = packet.protocol.data(packet.payload, clazz)
  const fields = {}
  for (const field of clazz.FIELDS) fields[field.source] = fieldToJson(field, data[field.name])
  const version = packet.protocol instanceof MavLinkProtocolV1 ? 1 : 2
  const signed = version === 2 && (packet.header.incompatibilityFlags & MavLinkProtocolV2.IFLAG_SIGNED) !== 0
  const out = {
    name: clazz.MSG_NAME, msgid: packet.header.msgid, sysid: packet.header.sysid, compid: packet.header.compid,
    seq: packet.header.seq, version, payload_length: packet.header.payloadLength, signed,
    signature_ok: signed && key && packet.signature ? packet.signature.matches(key) : null,
  }
  if (signed && packet.signature) {
    out.link_id = packet.signature.linkId
    out.timestamp = String(packet.signature.timestamp)
  }
  out.fields = fields
  return out
}

function encodeLine(line) {
  const request = JSON.parse(line)
  const clazz = BY_NAME.get(request.name)
  if (!clazz) return { error: `no definition named ${request.name}` }
  const message = new clazz()
  // Every field set from the request, absent ones zero: the class's own defaults must not leak in.
  for (const field of clazz.FIELDS) message[field.name] = fieldFromJson(field, request.fields?.[field.source])
  const sysid = request.sysid ?? 0, compid = request.compid ?? 0, seq = request.seq ?? 0
  if (request.version === 1) return { hex: new MavLinkProtocolV1(sysid, compid).serialize(message, seq).toString('hex') }
  const sign = request.sign
  const protocol = new MavLinkProtocolV2(sysid, compid, sign ? MavLinkProtocolV2.IFLAG_SIGNED : 0)
  let frame = protocol.serialize(message, seq)
  if (sign) {
    const key = hexKey(sign.key)
    const timestamp10us = BigInt(sign.timestamp)
    // sign() takes a wall time in ms and stores (ms - 2015-01-01) * 100: whole ms only. A timestamp
    // that is not a whole ms is then set through the signature object and the signature redone.
    const ms = MavLinkProtocolV2.SIGNATURE_START_TIME + Number(timestamp10us / 100n)
    frame = protocol.sign(frame, sign.link_id ?? 0, key, ms)
    if (timestamp10us % 100n !== 0n) {
      const signature = new MavLinkPacketSignature(frame)
      signature.timestamp = Number(timestamp10us)
      signature.signature = signature.calculate(key)
    }
  }
  return { hex: frame.toString('hex') }
}

function layoutLine(line) {
  const clazz = BY_NAME.get(line)
  if (!clazz) return { error: `no definition named ${line}` }
  return {
    name: clazz.MSG_NAME, msgid: clazz.MSG_ID, crc_extra: clazz.MAGIC_NUMBER, payload_length: clazz.PAYLOAD_LENGTH,
    fields: clazz.FIELDS.map(f => ({
      name: f.source, type: f.type, offset: f.offset, array_length: f.length, extension: f.extension,
    })),
  }
}

async function main() {
  const mode = process.argv[2]
  const keyAt = process.argv.indexOf('--key')
  const key = keyAt > 0 ? hexKey(process.argv[keyAt + 1]) : null
  if (!['decode', 'encode', 'layout'].includes(mode)) {
    process.stderr.write('usage: mavlink_peer.mjs decode [--key HEX64] | encode | layout (lines on stdin)\n')
    process.exit(2)
  }
  const lines = createInterface({ input: process.stdin, crlfDelay: Infinity })
  const out = []
  for await (const raw of lines) {
    const line = raw.trim()
    let result
    try {
      if (mode === 'decode') result = await decodeLine(line, key)
      else if (mode === 'encode') result = encodeLine(line)
      else result = layoutLine(line)
    } catch (error) {
      result = { error: String(error?.message ?? error) }
    }
    out.push(mode === 'encode' && result.hex !== undefined ? result.hex : JSON.stringify(result))
  }
  // One write at the end: the C++ side reads to EOF anyway, and this is much faster than a line each.
  process.stdout.write(out.length ? out.join('\n') + '\n' : '')
}

await main()
