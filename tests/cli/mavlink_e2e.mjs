// End to end against an independent MAVLink implementation (npm node-mavlink, pinned in the test command):
// this script is the ground station on loopback, rov-sim --realtime --mavlink-port 0 the vehicle.
// HEARTBEAT → AUTOPILOT_VERSION, PROTOCOL_VERSION, TIMESYNC, empty mission, SET_MESSAGE_INTERVAL, SET_MODE →
// depth_hold (DO_SET_MODE) → arm (ARM_DISARM) → MANUAL_CONTROL dive → centre → silence; checks
// our HEARTBEAT (type, armed flag, custom_mode), COMMAND_ACKs, ATTITUDE, SCALED_PRESSURE (the dive) and the
// link-loss STATUSTEXT; then SIGINT: exit 130 and a last HEARTBEAT that says disarmed.
//
// usage: node mavlink_e2e.mjs ROV_SIM REPO_ROOT OUT_DIR   (NODE_PATH or cwd must resolve node-mavlink)
import { createRequire } from 'node:module'
import { startRovSim } from './rov_sim_process.mjs'
import { groundStation } from './ground_station.mjs'
import { PassThrough } from 'node:stream'

const require = createRequire(process.cwd() + '/')
const { MavLinkPacketSplitter, MavLinkPacketParser, minimal, common, standard,
  MSG_ID_MAGIC_NUMBER } = require('node-mavlink')
const REGISTRY = { ...minimal.REGISTRY, ...standard.REGISTRY, ...common.REGISTRY }

import path from 'node:path'
const [rovSim, root, out] = process.argv.slice(2).map((p) => path.resolve(p))
const sleep = (ms) => new Promise((r) => setTimeout(r, ms))
const ctx = await startRovSim(rovSim, root, out, 'host_sim/scenarios/topside/mavlink.toml', [], 40000)
const { sim, sock, timers, port, fail, cleanup, watchdog } = ctx
if (!port) process.exit()
console.log('rov-sim mavlink port', port)

const gs = groundStation(ctx, require('node-mavlink'))
const { send, command, commandInt } = gs

// Everything we receive, decoded by node-mavlink.
const seen = { heartbeats: [], acks: [], texts: [], attitude: 0, pressures: [], positions: [], versions: [],
  protocols: [], timesyncs: [], counts: [], huds: [] }
const input = new PassThrough()
// PROTOCOL_VERSION (300) is not in the npm mappings: its CRC_EXTRA (217, the C headers') is added so the frame
// is CRC-checked and kept; its payload is read by hand below.
const reader = input.pipe(new MavLinkPacketSplitter({}, { magicNumbers: { ...MSG_ID_MAGIC_NUMBER, 300: 217 } }))
  .pipe(new MavLinkPacketParser())
reader.on('data', (packet) => {
  if (packet.header.msgid === 300) {
    const p = Buffer.concat([packet.payload, Buffer.alloc(22)])
    seen.protocols.push({ version: p.readUInt16LE(0), min: p.readUInt16LE(2), max: p.readUInt16LE(4) })
    return
  }
  const clazz = REGISTRY[packet.header.msgid]
  if (!clazz) return
  const d = packet.protocol.data(packet.payload, clazz)
  if (clazz === minimal.Heartbeat) seen.heartbeats.push({ t: Date.now(), sys: packet.header.sysid, ...d })
  else if (clazz === common.CommandAck) seen.acks.push(d)
  else if (clazz === common.StatusText) seen.texts.push({ t: Date.now(), severity: d.severity, text: d.text })
  else if (clazz === common.Attitude) seen.attitude++
  else if (clazz === common.ScaledPressure) seen.pressures.push({ t: Date.now(), p: d.pressAbs })
  else if (clazz === common.LocalPositionNed) seen.positions.push({ t: Date.now(), z: d.z })
  else if (clazz === standard.AutopilotVersion) seen.versions.push(d)
  else if (clazz === common.TimeSync) seen.timesyncs.push(d)
  else if (clazz === common.MissionCount) seen.counts.push(d)
  else if (clazz === common.VfrHud) seen.huds.push({ t: Date.now(), ...d })
})
sock.on('message', (m) => input.write(m))
await new Promise((r) => sock.bind(0, '127.0.0.1', r))

const gcsHeartbeat = gs.heartbeat
let stick = 500
const manual = () => {
  const mc = new common.ManualControl()
  mc.target = 1
  mc.x = 0; mc.y = 0; mc.r = 0; mc.buttons = 0
  mc.z = stick
  send(mc)
}
const waitFor = (what, pred, ms) => gs.waitFor(what, pred, ms, 20)

gcsHeartbeat()
timers.push(setInterval(gcsHeartbeat, 500))
if (!await waitFor('our HEARTBEAT', () => seen.heartbeats.length > 0, 5000)) process.exit()
const hb0 = seen.heartbeats[0]
if (hb0.type !== 12 || hb0.sys !== 1) fail('HEARTBEAT type/sysid ' + hb0.type + '/' + hb0.sys)
console.log('first HEARTBEAT: type', hb0.type, 'base_mode', hb0.baseMode, 'custom_mode', hb0.customMode)

// What a ground station asks on connect: AUTOPILOT_VERSION (REQUEST_MESSAGE by COMMAND_LONG), PROTOCOL_VERSION
// (by COMMAND_INT), TIMESYNC, the mission list, a message interval; each acknowledged or answered.
command(512, 148) // MAV_CMD_REQUEST_MESSAGE AUTOPILOT_VERSION
if (!await waitFor('AUTOPILOT_VERSION', () => seen.versions.length > 0 &&
  seen.acks.some((a) => a.command === 512 && a.result === 0), 2000)) process.exit()
const caps = BigInt(seen.versions[0].capabilities)
for (const [bit, name] of [[8192n, 'MAVLINK2'], [8n, 'COMMAND_INT'], [64n, 'SET_ATTITUDE_TARGET'],
  [128n, 'SET_POSITION_TARGET_LOCAL_NED']]) if (!(caps & bit)) fail('AUTOPILOT_VERSION lacks ' + name)
const acks512 = seen.acks.filter((a) => a.command === 512).length
commandInt(512, 300) // the same by COMMAND_INT: PROTOCOL_VERSION
if (!await waitFor('PROTOCOL_VERSION + COMMAND_INT ack', () => seen.protocols.length > 0 &&
  seen.acks.filter((a) => a.command === 512).length > acks512, 2000)) process.exit()
if (seen.protocols[0].version !== 200 || seen.protocols[0].min !== 100) fail('PROTOCOL_VERSION ' + JSON.stringify(seen.protocols[0]))
const ts = new common.TimeSync()
ts.tc1 = 0n
ts.ts1 = 123456789n
send(ts)
const ml = new common.MissionRequestList()
ml.targetSystem = 1
ml.targetComponent = 1
ml.missionType = 0
send(ml)
command(511, 74, 100000) // MAV_CMD_SET_MESSAGE_INTERVAL VFR_HUD every 100 ms
if (!await waitFor('TIMESYNC answer', () => seen.timesyncs.some((t) => BigInt(t.ts1) === 123456789n && BigInt(t.tc1) > 0n), 2000)) process.exit()
if (!await waitFor('MISSION_COUNT 0', () => seen.counts.some((c) => c.count === 0), 2000)) process.exit()
if (!await waitFor('SET_MESSAGE_INTERVAL ack', () => seen.acks.some((a) => a.command === 511 && a.result === 0), 2000)) process.exit()
const hudFrom = Date.now()
await sleep(1000)
const huds = seen.huds.filter((h) => h.t >= hudFrom).length
if (huds < 7 || huds > 13) fail('VFR_HUD at 10 Hz: ' + huds + ' in 1 s')
command(31337, 0) // an unknown command: UNSUPPORTED, not silence
if (!await waitFor('UNSUPPORTED ack', () => seen.acks.some((a) => a.command === 31337 && a.result === 3), 2000)) process.exit()
// Hostile params (no message id, no mode): UNSUPPORTED, and the link goes on.
const unsupported512 = () => seen.acks.filter((a) => a.command === 512 && a.result === 3).length
for (const p of [1e30, -1, NaN, 148.5]) command(512, p)
if (!await waitFor('UNSUPPORTED for hostile REQUEST_MESSAGE params', () => unsupported512() === 4, 2000)) process.exit()
// SET_MODE (the legacy message) to manual: the HEARTBEAT's custom_mode follows.
const sm = new common.SetMode()
sm.targetSystem = 1
sm.baseMode = 1 // MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
sm.customMode = 19
const smAt = Date.now()
send(sm)
if (!await waitFor('HEARTBEAT in manual after SET_MODE',
  () => seen.heartbeats.some((h) => h.t > smAt && h.customMode === 19), 2500)) process.exit()
console.log('connect: AUTOPILOT_VERSION capabilities', caps.toString(), '| PROTOCOL_VERSION', JSON.stringify(seen.protocols[0]),
  '| TIMESYNC, MISSION_COUNT 0 | VFR_HUD', huds, 'in 1 s at 10 Hz')

command(176, 1, 2) // MAV_CMD_DO_SET_MODE, custom mode 2 = depth_hold
if (!await waitFor('DO_SET_MODE ack', () => seen.acks.some((a) => a.command === 176), 2000)) process.exit()
if (seen.acks.find((a) => a.command === 176).result !== 0) fail('DO_SET_MODE not accepted')
command(400, 1) // MAV_CMD_COMPONENT_ARM_DISARM, arm
if (!await waitFor('ARM ack', () => seen.acks.some((a) => a.command === 400), 2000)) process.exit()
const armAck = seen.acks.find((a) => a.command === 400)
if (armAck.result !== 0) fail('arming not accepted: ' + armAck.result + ' ' + JSON.stringify(seen.texts))
const armedSince = Date.now()
if (!await waitFor('armed depth_hold HEARTBEAT',
  () => seen.heartbeats.some((h) => h.t > armedSince && (h.baseMode & 128) && h.customMode === 2), 2500)) process.exit()

const p0 = seen.pressures.at(-1).p
timers.push(setInterval(manual, 100))
stick = 150 // z below 500: descend
await sleep(3000)
stick = 500 // centred: hold the depth reached
await sleep(1500)
const p1 = seen.pressures.at(-1).p
const dove_m = (p1 - p0) * 100 / (1000 * 9.80665)
console.log('SCALED_PRESSURE', p0.toFixed(1), '->', p1.toFixed(1), 'hPa: dove', dove_m.toFixed(2), 'm;',
  'LOCAL_POSITION_NED z', seen.positions.at(-1).z.toFixed(2), 'm;', seen.attitude, 'ATTITUDE')
if (!(dove_m > 0.4)) fail('did not dive: ' + dove_m.toFixed(3) + ' m')
if (seen.attitude < 50) fail('too few ATTITUDE messages: ' + seen.attitude)
const last = seen.heartbeats.at(-1)
if (!(last.baseMode & 128) || last.customMode !== 2) fail('not armed in depth_hold: ' + JSON.stringify(last))
const hud = seen.huds.at(-1)
if (!(hud.alt < -0.4)) fail('VFR_HUD alt should be minus the depth: ' + JSON.stringify(hud))

// Silence: no heartbeat, no sticks. The scenario's link timeout is 1 s.
for (const t of timers) clearInterval(t)
timers.length = 0
const silentSince = Date.now()
if (!await waitFor('link-loss STATUSTEXT',
  () => seen.texts.some((s) => s.t > silentSince && /link_lost/.test(s.text)), 4000)) process.exit()
const lossText = seen.texts.find((s) => s.t > silentSince && /link_lost/.test(s.text))
console.log('STATUSTEXT after', Date.now() - silentSince, 'ms of silence:', JSON.stringify(lossText.text),
  'severity', lossText.severity)
console.log('all STATUSTEXT:', seen.texts.map((s) => s.text).join(' | '))

// SIGINT: rov-sim stops like rov-fw (thrusters neutral, exit 130) and its last HEARTBEAT says disarmed.
const killedAt = Date.now()
const exited = new Promise((resolve) => sim.on('exit', (code, signal) => resolve({ code, signal })))
sim.kill('SIGINT')
const ex = await Promise.race([exited, sleep(5000).then(() => null)])
if (!ex) fail('rov-sim did not stop within 5 s of SIGINT')
else if (ex.code !== 130) fail('rov-sim exit ' + JSON.stringify(ex) + ' after SIGINT, expected 130')
await sleep(100)
const final = seen.heartbeats.filter((h) => h.t >= killedAt).at(-1)
if (!final) fail('no HEARTBEAT after SIGINT')
else if (final.baseMode & 128) fail('last HEARTBEAT still armed: ' + JSON.stringify(final))
else console.log('last HEARTBEAT after SIGINT: base_mode', final.baseMode, 'system_status', final.systemStatus)
clearTimeout(watchdog)
cleanup()
console.log(process.exitCode ? 'FAILED' : 'PASS')
