#!/usr/bin/env node
// A scripted fake PX4 (as PX4 SITL behaves towards an offboard companion) for glint-mavlink's
// end-to-end conformance test (test/autopilot/conformance/test_bridge_peer.cpp). Its MAVLink is
// node-mavlink's (not glint's codec): frames made by MavLinkProtocolV2.serialize, read by
// node-mavlink's own splitter (CRC check) and parser, called synchronously per datagram so every
// frame keeps its receipt time.
//
//   node fake_autopilot.mjs SCENARIO [--port P] [--duration S] [--after S] [--dropout S] [--disarmed]
//
// It binds 127.0.0.1:P (UDP; 0: any free port, announced on stderr as "listening on 127.0.0.1:P"),
// learns the bridge's address from the first datagram it receives (glint-mavlink sends a HEARTBEAT
// first) and from then on behaves as PX4:
// - HEARTBEAT at 1 Hz: MAV_TYPE_QUADROTOR, MAV_AUTOPILOT_PX4, base_mode CUSTOM_MODE_ENABLED
//   (| SAFETY_ARMED once armed; armed from the start unless --disarmed), custom_mode = main << 16 |
//   sub << 24, starting in POSCTL (3 << 16);
// - ATTITUDE + LOCAL_POSITION_NED at 50 Hz on a known trajectory (trajectoryAt below; the C++ test
//   mirrors it): constant velocity (0.5, -0.2, -0.1) m/s NED from (0, 0, -2) m, yaw 0.3 rad turning
//   at 0.05 rad/s, roll 0.05, pitch -0.02;
// - COMMAND_ACK for every COMMAND_LONG. DO_SET_MODE (176) into OFFBOARD (param2 = 6) is accepted only
//   with >= 5 SET_POSITION_TARGET_LOCAL_NED received in the last 1 s, a stream well above PX4's
//   2 Hz (else TEMPORARILY_REJECTED);
//   other PX4 modes (POSCTL, AUTO.LOITER, ...) accepted; COMPONENT_ARM_DISARM (400) arms/disarms;
//   anything else UNSUPPORTED;
// - its own offboard-loss failsafe: in OFFBOARD without a setpoint for 0.5 s -> AUTO.LOITER
//   (4 << 16 | 3 << 24).
// The scenarios:
//   handshake       just behave;
//   pilot-takeover  --after S in OFFBOARD the pilot switches to POSCTL;
//   failsafe        --after S in OFFBOARD the uplink drops out for --dropout S (frames from the
//                   bridge are still recorded, marked dropped, but not acted on): the failsafe above
//                   takes the vehicle to AUTO.LOITER;
//   silent          --after S from its first HEARTBEAT it sends no more HEARTBEATs (telemetry goes on).
// At --duration S from the start (or on SIGTERM/SIGINT) it prints one JSON report on stdout and
// exits 0. Times in the report are CLOCK_MONOTONIC µs (process.hrtime, = the C++ steady_clock)
// unless named *_wall_us (CLOCK_REALTIME µs).
import dgram from 'node:dgram'
import { performance } from 'node:perf_hooks'
import {
  minimal, common, MavLinkProtocolV2, MavLinkPacketSplitter, MavLinkPacketParser,
} from 'node-mavlink'

// ---------------------------------------------------------------------------------------------
// Options.

const SCENARIOS = ['handshake', 'pilot-takeover', 'failsafe', 'silent']
function parseArgs(argv) {
  const o = { scenario: argv[0], port: 0, duration_s: 10, after_s: 2, dropout_s: 0.8, disarmed: false }
  for (let k = 1; k < argv.length; ++k) {
    const a = argv[k]
    const num = () => {
      const v = Number(argv[++k])
      if (!Number.isFinite(v) || v < 0) throw new Error(`${a} needs a number >= 0`)
      return v
    }
    if (a === '--port') o.port = num()
    else if (a === '--duration') o.duration_s = num()
    else if (a === '--after') o.after_s = num()
    else if (a === '--dropout') o.dropout_s = num()
    else if (a === '--disarmed') o.disarmed = true
    else throw new Error(`unknown option ${a}`)
  }
  if (!SCENARIOS.includes(o.scenario)) throw new Error(`scenario must be one of ${SCENARIOS.join(', ')}`)
  return o
}

let opts
try {
  opts = parseArgs(process.argv.slice(2))
} catch (error) {
  process.stderr.write(`fake_autopilot: ${error.message}\nusage: fake_autopilot.mjs ${SCENARIOS.join('|')} ` +
    '[--port P] [--duration S] [--after S] [--dropout S] [--disarmed]\n')
  process.exit(2)
}

// ---------------------------------------------------------------------------------------------
// Constants, clocks, the trajectory.

const SYSID = 1, COMPID = 1                          // PX4's autopilot
const MAV_TYPE_QUADROTOR = 2, MAV_AUTOPILOT_PX4 = 12
const MODE_FLAG_CUSTOM = 1, MODE_FLAG_ARMED = 128
const MAV_STATE_STANDBY = 3, MAV_STATE_ACTIVE = 4
const CMD_DO_SET_MODE = 176, CMD_ARM_DISARM = 400
const RESULT = { ACCEPTED: 0, TEMPORARILY_REJECTED: 1, DENIED: 2, UNSUPPORTED: 3 }
const PX4_MAIN = { MANUAL: 1, ALTCTL: 2, POSCTL: 3, AUTO: 4, ACRO: 5, OFFBOARD: 6, STABILIZED: 7 }
const PX4_SUB_AUTO_LOITER = 3
const px4Mode = (main, sub = 0) => ((main << 16) | (sub << 24)) >>> 0
const POSCTL = px4Mode(PX4_MAIN.POSCTL)
const OFFBOARD = px4Mode(PX4_MAIN.OFFBOARD)
const LOITER = px4Mode(PX4_MAIN.AUTO, PX4_SUB_AUTO_LOITER)
const mainOf = m => (m >>> 16) & 0xff
const subOf = m => (m >>> 24) & 0xff
function modeName(m) {
  const main = Object.keys(PX4_MAIN).find(k => PX4_MAIN[k] === mainOf(m)) ?? `MODE_${mainOf(m)}`
  if (mainOf(m) === PX4_MAIN.AUTO) return main + '.' + (['', 'READY', 'TAKEOFF', 'LOITER', 'MISSION', 'RTL', 'LAND'][subOf(m)] ?? subOf(m))
  return main
}

const OFFBOARD_WINDOW_US = 1_000_000, OFFBOARD_MIN_SETPOINTS = 5  // the OFFBOARD entry rule
const OFFBOARD_LOSS_US = 500_000                                    // the offboard-loss failsafe
const HEARTBEAT_PERIOD_MS = 1000, TELEMETRY_PERIOD_MS = 20

const monoUs = () => Number(process.hrtime.bigint() / 1000n)
const wallUs = () => Math.round((performance.timeOrigin + performance.now()) * 1000)
const bootMonoUs = monoUs()
const bootWallUs = wallUs()
const bootMs = () => Math.floor((monoUs() - bootMonoUs) / 1000)  // time_boot_ms

// The trajectory at t = time_boot_ms / 1000 (NED, FRD; rad). The C++ test mirrors these
// expressions exactly (in doubles, then float32 as MAVLink carries them).
const TRAJ = { vx: 0.5, vy: -0.2, vz: -0.1, z0: -2.0, yaw0: 0.3, yaw_rate: 0.05, roll: 0.05, pitch: -0.02 }
function trajectoryAt(tms) {
  const t = tms / 1000
  return {
    x: TRAJ.vx * t, y: TRAJ.vy * t, z: TRAJ.z0 + TRAJ.vz * t,
    vx: TRAJ.vx, vy: TRAJ.vy, vz: TRAJ.vz,
    roll: TRAJ.roll, pitch: TRAJ.pitch, yaw: TRAJ.yaw0 + TRAJ.yaw_rate * t,
    // body rates giving that Euler yaw rate with q = 0: r = yaw_rate cos(pitch) / cos(roll)
    rollspeed: 0, pitchspeed: 0, yawspeed: TRAJ.yaw_rate * Math.cos(TRAJ.pitch) / Math.cos(TRAJ.roll),
  }
}

// ---------------------------------------------------------------------------------------------
// node-mavlink, synchronously: its splitter (framing, CRC) and parser, per datagram.

const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY }

class CollectingSplitter extends MavLinkPacketSplitter {
  collected = []
  push(chunk) {
    if (chunk !== null) this.collected.push(chunk)
    return true
  }
}
const splitter = new CollectingSplitter()
const packetParser = new MavLinkPacketParser()

function decodeDatagram(buffer) {
  splitter.collected = []
  splitter._transform(buffer, 'buffer', () => {})
  const out = []
  for (const chunk of splitter.collected) {
    let packet = null
    packetParser._transform(chunk, 'buffer', (error, p) => { if (!error) packet = p })
    if (!packet) continue
    const clazz = REGISTRY[packet.header.msgid]
    if (!clazz) continue
    out.push({ header: packet.header, name: clazz.MSG_NAME, data: packet.protocol.data(packet.payload, clazz) })
  }
  return out
}

const protocol = new MavLinkProtocolV2(SYSID, COMPID)
let seq = 0
const socket = dgram.createSocket('udp4')
let bridge = null  // { address, port }
function send(message) {
  if (!bridge) return
  const frame = protocol.serialize(message, seq)
  seq = (seq + 1) & 0xff
  socket.send(frame, bridge.port, bridge.address)
}

// ---------------------------------------------------------------------------------------------
// State and the record.

let customMode = POSCTL
let armed = !opts.disarmed
let heartbeatsStopped = false
let firstHeartbeatSentUs = null
let offboardSinceUs = null     // in OFFBOARD since (the current stint)
let dropoutUntilUs = null, dropoutDone = false, takeoverDone = false
let lastSetpointUs = null
const recentSetpoints = []     // receipt times (acted on) within the OFFBOARD window

const report = {
  fake_autopilot: 1,
  scenario: opts.scenario,
  options: opts,
  boot_mono_us: bootMonoUs,
  boot_wall_us: bootWallUs,
  trajectory: TRAJ,
  port: null,
  bridge_address: null,
  first_datagram: null,          // the name of the first frame received
  first_bridge_heartbeat_us: null,
  bridge_heartbeats: 0,
  bridge_heartbeat_kinds: {},    // "type/autopilot" -> count
  bridge_sysid: null, bridge_compid: null,
  frames_in: 0, frames_by_name: {}, seq_gaps: 0, crc_errors: 0, unknown_frames: 0,
  first_setpoint_us: null,
  setpoint_before_bridge_heartbeat: false,
  setpoints: 0,
  setpoints_dropped: 0,
  first_do_set_mode_us: null,
  setpoints_before_first_do_set_mode: null,
  setpoint_rate_per_s: [],       // setpoints received per 1 s since the first
  type_masks: {},                // decimal mask -> count
  frames: {},                    // coordinate_frame -> count
  setpoint_targets: {},          // "sys/comp" -> count
  setpoint_values: [],           // distinct (vx, vy, vz, yaw_rate): count, first_us, last_us
  setpoint_timeline: [],         // (t_us, value) whenever the value changes (first 400)
  setpoint_gap_max_us: 0,        // the longest pause between two setpoints acted on, in OFFBOARD
  commands: [],                  // every COMMAND_LONG
  arm_command_received: false,
  arm_commands: 0,
  modes: [],                     // every mode change: t_us, custom_mode, name, reason
  offboard_entered_us: null,     // the first time
  offboard_left_us: null,        // the first time after entering
  do_set_mode_after_offboard_left: 0,
  failsafes: [],
  dropout: null,                 // { from_us, until_us }
  armed_changes: [],
  heartbeats_sent: 0, first_heartbeat_sent_us: null, last_heartbeat_sent_us: null, heartbeats_stopped_us: null,
  heartbeat_log: [],             // t_us, custom_mode, base_mode of every HEARTBEAT sent
  telemetry_sent: 0, first_telemetry_us: null, last_telemetry_us: null,
  end_mono_us: null,
  final_mode: null, final_armed: null,
}

function setMode(mode, reason, now) {
  if (mode === customMode) return
  const wasOffboard = mainOf(customMode) === PX4_MAIN.OFFBOARD
  customMode = mode
  report.modes.push({ t_us: now, custom_mode: mode, name: modeName(mode), reason })
  const isOffboard = mainOf(mode) === PX4_MAIN.OFFBOARD
  if (isOffboard) {
    offboardSinceUs = now
    lastSetpointUs = Math.max(lastSetpointUs ?? now, now - 1)  // the failsafe counts from entry at worst
    if (report.offboard_entered_us === null) report.offboard_entered_us = now
  } else if (wasOffboard) {
    offboardSinceUs = null
    if (report.offboard_entered_us !== null && report.offboard_left_us === null) report.offboard_left_us = now
  }
  process.stderr.write(`fake_autopilot: mode ${modeName(mode)} (${reason}) at +${((now - bootMonoUs) / 1e6).toFixed(3)} s\n`)
}
report.modes.push({ t_us: bootMonoUs, custom_mode: customMode, name: modeName(customMode), reason: 'boot' })

function setArmed(value, reason, now) {
  if (armed === value) return
  armed = value
  report.armed_changes.push({ t_us: now, armed: value, reason })
}

// ---------------------------------------------------------------------------------------------
// What comes from the bridge.

function onSetpoint(m, now, dropped) {
  if (report.first_setpoint_us === null) {
    report.first_setpoint_us = now
    report.setpoint_before_bridge_heartbeat = report.first_bridge_heartbeat_us === null
  }
  ++report.setpoints
  const bin = Math.floor((now - report.first_setpoint_us) / 1e6)
  while (report.setpoint_rate_per_s.length <= bin) report.setpoint_rate_per_s.push(0)
  ++report.setpoint_rate_per_s[bin]
  report.type_masks[m.typeMask] = (report.type_masks[m.typeMask] ?? 0) + 1
  report.frames[m.coordinateFrame] = (report.frames[m.coordinateFrame] ?? 0) + 1
  const target = `${m.targetSystem}/${m.targetComponent}`
  report.setpoint_targets[target] = (report.setpoint_targets[target] ?? 0) + 1
  const key = [m.vx, m.vy, m.vz, m.yawRate].join(',')
  let value = report.setpoint_values.find(v => v.key === key)
  if (!value) {
    value = { key, vx: m.vx, vy: m.vy, vz: m.vz, yaw_rate: m.yawRate, count: 0, first_us: now, last_us: now }
    if (report.setpoint_values.length < 50) report.setpoint_values.push(value)
  }
  if (value) {
    ++value.count
    value.last_us = now
  }
  const tl = report.setpoint_timeline
  if ((tl.length === 0 || tl[tl.length - 1].key !== key) && tl.length < 400)
    tl.push({ t_us: now, key, vx: m.vx, vy: m.vy, vz: m.vz, yaw_rate: m.yawRate, position_ignored: (m.typeMask & 7) === 7 })
  if (dropped) {
    ++report.setpoints_dropped
    return
  }
  if (offboardSinceUs !== null && lastSetpointUs !== null)
    report.setpoint_gap_max_us = Math.max(report.setpoint_gap_max_us, now - lastSetpointUs)
  lastSetpointUs = now
  recentSetpoints.push(now)
}

function onCommandLong(header, m, now, dropped) {
  const params = [m._param1, m._param2, m._param3, m._param4, m._param5, m._param6, m._param7]
  const entry = {
    t_us: now, command: m.command, params, target_system: m.targetSystem, target_component: m.targetComponent,
    confirmation: m.confirmation, mode_before: customMode, mode_before_name: modeName(customMode), armed_before: armed,
    dropped, result: null,
  }
  report.commands.push(entry)
  if (m.command === CMD_DO_SET_MODE) {
    if (report.first_do_set_mode_us === null) {
      report.first_do_set_mode_us = now
      report.setpoints_before_first_do_set_mode = report.setpoints
    }
    if (report.offboard_left_us !== null) ++report.do_set_mode_after_offboard_left
  }
  if (m.command === CMD_ARM_DISARM) {
    ++report.arm_commands
    report.arm_command_received = true
  }
  if (dropped) return  // lost in the dropout: neither acted on nor acknowledged
  if (m.targetSystem !== SYSID && m.targetSystem !== 0) return  // not for us: PX4 stays silent
  let result = RESULT.UNSUPPORTED
  if (m.command === CMD_DO_SET_MODE) {
    const main = Math.round(params[1]), sub = Math.round(params[2])
    if ((Math.round(params[0]) & MODE_FLAG_CUSTOM) === 0) {
      result = RESULT.DENIED
    } else if (main === PX4_MAIN.OFFBOARD) {
      while (recentSetpoints.length && now - recentSetpoints[0] > OFFBOARD_WINDOW_US) recentSetpoints.shift()
      entry.setpoints_last_1s = recentSetpoints.length
      if (recentSetpoints.length >= OFFBOARD_MIN_SETPOINTS) {
        result = RESULT.ACCEPTED
        setMode(OFFBOARD, 'DO_SET_MODE', now)
      } else {
        result = RESULT.TEMPORARILY_REJECTED
      }
    } else if (main >= PX4_MAIN.MANUAL && main <= PX4_MAIN.STABILIZED) {
      result = RESULT.ACCEPTED
      setMode(px4Mode(main, main === PX4_MAIN.AUTO ? sub : 0), 'DO_SET_MODE', now)
    } else {
      result = RESULT.UNSUPPORTED
    }
  } else if (m.command === CMD_ARM_DISARM) {
    result = RESULT.ACCEPTED
    setArmed(Math.round(params[0]) === 1, 'COMPONENT_ARM_DISARM', now)
  }
  entry.result = result
  const ack = new common.CommandAck()
  ack.command = m.command
  ack.result = result
  ack.progress = 0
  ack.resultParam2 = 0
  ack.targetSystem = header.sysid
  ack.targetComponent = header.compid
  send(ack)
}

let lastSeqFromBridge = null
socket.on('message', (buffer, rinfo) => {
  const now = monoUs()
  if (!bridge) {
    bridge = { address: rinfo.address, port: rinfo.port }
    report.bridge_address = `${rinfo.address}:${rinfo.port}`
    startSending()
  }
  if (rinfo.address !== bridge.address || rinfo.port !== bridge.port) return
  const crcBefore = splitter.invalidPackages, unknownBefore = splitter.unknownPackagesCount
  const frames = decodeDatagram(buffer)
  report.crc_errors += splitter.invalidPackages - crcBefore
  report.unknown_frames += splitter.unknownPackagesCount - unknownBefore
  const dropped = dropoutUntilUs !== null && now < dropoutUntilUs
  for (const { header, name, data } of frames) {
    ++report.frames_in
    report.frames_by_name[name] = (report.frames_by_name[name] ?? 0) + 1
    if (report.first_datagram === null) report.first_datagram = name
    if (lastSeqFromBridge !== null && header.seq !== ((lastSeqFromBridge + 1) & 0xff)) ++report.seq_gaps
    lastSeqFromBridge = header.seq
    if (name === 'HEARTBEAT') {
      if (report.first_bridge_heartbeat_us === null) report.first_bridge_heartbeat_us = now
      ++report.bridge_heartbeats
      const kind = `${data.type}/${data.autopilot}`
      report.bridge_heartbeat_kinds[kind] = (report.bridge_heartbeat_kinds[kind] ?? 0) + 1
      report.bridge_sysid = header.sysid
      report.bridge_compid = header.compid
    } else if (name === 'SET_POSITION_TARGET_LOCAL_NED') {
      onSetpoint(data, now, dropped)
    } else if (name === 'COMMAND_LONG') {
      onCommandLong(header, data, now, dropped)
    }
  }
})

// ---------------------------------------------------------------------------------------------
// What goes to the bridge, and the scripts.

function sendHeartbeat() {
  const now = monoUs()
  if (opts.scenario === 'silent' && firstHeartbeatSentUs !== null && now - firstHeartbeatSentUs >= opts.after_s * 1e6) {
    if (!heartbeatsStopped) {
      heartbeatsStopped = true
      report.heartbeats_stopped_us = now
      process.stderr.write(`fake_autopilot: heartbeats stopped at +${((now - bootMonoUs) / 1e6).toFixed(3)} s\n`)
    }
    return
  }
  const hb = new minimal.Heartbeat()
  hb.type = MAV_TYPE_QUADROTOR
  hb.autopilot = MAV_AUTOPILOT_PX4
  hb.baseMode = MODE_FLAG_CUSTOM | (armed ? MODE_FLAG_ARMED : 0)
  hb.customMode = customMode
  hb.systemStatus = armed ? MAV_STATE_ACTIVE : MAV_STATE_STANDBY
  hb.mavlinkVersion = 3
  send(hb)
  if (firstHeartbeatSentUs === null) firstHeartbeatSentUs = now
  ++report.heartbeats_sent
  if (report.first_heartbeat_sent_us === null) report.first_heartbeat_sent_us = now
  report.last_heartbeat_sent_us = now
  report.heartbeat_log.push({ t_us: now, custom_mode: customMode, base_mode: hb.baseMode })
}

function sendTelemetry() {
  const now = monoUs()
  const tms = bootMs()
  const s = trajectoryAt(tms)
  const att = new common.Attitude()
  att.timeBootMs = tms
  att.roll = s.roll; att.pitch = s.pitch; att.yaw = s.yaw
  att.rollspeed = s.rollspeed; att.pitchspeed = s.pitchspeed; att.yawspeed = s.yawspeed
  send(att)
  const pos = new common.LocalPositionNed()
  pos.timeBootMs = tms
  pos.x = s.x; pos.y = s.y; pos.z = s.z
  pos.vx = s.vx; pos.vy = s.vy; pos.vz = s.vz
  send(pos)
  ++report.telemetry_sent
  if (report.first_telemetry_us === null) report.first_telemetry_us = now
  report.last_telemetry_us = now
}

// Every 10 ms: the failsafe and the scripted events.
function script() {
  const now = monoUs()
  const inOffboard = mainOf(customMode) === PX4_MAIN.OFFBOARD
  if (opts.scenario === 'pilot-takeover' && inOffboard && !takeoverDone && now - offboardSinceUs >= opts.after_s * 1e6) {
    takeoverDone = true
    setMode(POSCTL, 'pilot', now)
  }
  if (opts.scenario === 'failsafe' && inOffboard && !dropoutDone && now - offboardSinceUs >= opts.after_s * 1e6) {
    dropoutDone = true
    dropoutUntilUs = now + opts.dropout_s * 1e6
    report.dropout = { from_us: now, until_us: dropoutUntilUs }
    process.stderr.write(`fake_autopilot: uplink dropout for ${opts.dropout_s} s at +${((now - bootMonoUs) / 1e6).toFixed(3)} s\n`)
  }
  if (mainOf(customMode) === PX4_MAIN.OFFBOARD && lastSetpointUs !== null && now - lastSetpointUs > OFFBOARD_LOSS_US) {
    report.failsafes.push({ t_us: now, kind: 'offboard_loss', last_setpoint_us: lastSetpointUs })
    setMode(LOITER, 'offboard_loss_failsafe', now)
  }
}

let started = false
function startSending() {
  if (started) return
  started = true
  sendHeartbeat()
  sendTelemetry()
  setInterval(sendHeartbeat, HEARTBEAT_PERIOD_MS)
  setInterval(sendTelemetry, TELEMETRY_PERIOD_MS)
}
setInterval(script, 10)

function finish() {
  report.end_mono_us = monoUs()
  report.final_mode = modeName(customMode)
  report.final_armed = armed
  for (const v of report.setpoint_values) delete v.key
  for (const v of report.setpoint_timeline) delete v.key
  process.stdout.write(JSON.stringify(report) + '\n', () => process.exit(0))
}
process.on('SIGTERM', finish)
process.on('SIGINT', finish)

socket.on('error', error => {
  process.stderr.write(`fake_autopilot: socket error: ${error.message}\n`)
  process.exit(1)
})
socket.bind(opts.port, '127.0.0.1', () => {
  report.port = socket.address().port
  process.stderr.write(`fake_autopilot: ${opts.scenario}: listening on 127.0.0.1:${report.port}\n`)
  setTimeout(finish, opts.duration_s * 1000)
})
