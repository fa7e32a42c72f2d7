// End to end against an independent MAVLink implementation (npm node-mavlink, pinned in the test command):
// this script is the ground station on loopback, rov-sim --realtime --mavlink-port 0 the vehicle.
// HEARTBEAT → depth_hold (DO_SET_MODE) → arm (ARM_DISARM) → MANUAL_CONTROL dive → centre → silence; checks
// our HEARTBEAT (type, armed flag, custom_mode), COMMAND_ACKs, ATTITUDE, SCALED_PRESSURE (the dive) and the
// link-loss STATUSTEXT; then SIGINT: exit 130 and a last HEARTBEAT that says disarmed.
//
// usage: node mavlink_e2e.mjs ROV_SIM REPO_ROOT OUT_DIR   (NODE_PATH or cwd must resolve node-mavlink)
import { createRequire } from 'node:module'
import { startRovSim } from './rov_sim_process.mjs'
import { PassThrough } from 'node:stream'

const require = createRequire(process.cwd() + '/')
const { MavLinkProtocolV2, MavLinkPacketSplitter, MavLinkPacketParser, minimal, common } = require('node-mavlink')
const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY }

import path from 'node:path'
const [rovSim, root, out] = process.argv.slice(2).map((p) => path.resolve(p))
const sleep = (ms) => new Promise((r) => setTimeout(r, ms))
const ctx = await startRovSim(rovSim, root, out, 'host_sim/scenarios/topside/mavlink.toml', [], 40000)
const { sim, sock, timers, port, fail, cleanup, watchdog } = ctx
if (!port) process.exit()
console.log('rov-sim mavlink port', port)

const proto = new MavLinkProtocolV2(255, 190)
let seq = 0
const send = (msg) => sock.send(proto.serialize(msg, seq++ & 255), port, '127.0.0.1')

// Everything we receive, decoded by node-mavlink.
const seen = { heartbeats: [], acks: [], texts: [], attitude: 0, pressures: [], positions: [] }
const input = new PassThrough()
const reader = input.pipe(new MavLinkPacketSplitter()).pipe(new MavLinkPacketParser())
reader.on('data', (packet) => {
  const clazz = REGISTRY[packet.header.msgid]
  if (!clazz) return
  const d = packet.protocol.data(packet.payload, clazz)
  if (clazz === minimal.Heartbeat) seen.heartbeats.push({ t: Date.now(), sys: packet.header.sysid, ...d })
  else if (clazz === common.CommandAck) seen.acks.push(d)
  else if (clazz === common.StatusText) seen.texts.push({ t: Date.now(), severity: d.severity, text: d.text })
  else if (clazz === common.Attitude) seen.attitude++
  else if (clazz === common.ScaledPressure) seen.pressures.push({ t: Date.now(), p: d.pressAbs })
  else if (clazz === common.LocalPositionNed) seen.positions.push({ t: Date.now(), z: d.z })
})
sock.on('message', (m) => input.write(m))
await new Promise((r) => sock.bind(0, '127.0.0.1', r))

const gcsHeartbeat = () => {
  const hb = new minimal.Heartbeat()
  hb.type = 6 // MAV_TYPE_GCS
  hb.autopilot = 8 // MAV_AUTOPILOT_INVALID
  hb.baseMode = 0
  hb.customMode = 0
  hb.systemStatus = 4
  hb.mavlinkVersion = 3
  send(hb)
}
const command = (cmd, p1, p2 = 0) => {
  const c = new common.CommandLong()
  c.targetSystem = 1
  c.targetComponent = 1
  c.command = cmd
  c._param1 = p1
  c._param2 = p2
  send(c)
}
let stick = 500
const manual = () => {
  const mc = new common.ManualControl()
  mc.target = 1
  mc.x = 0; mc.y = 0; mc.r = 0; mc.buttons = 0
  mc.z = stick
  send(mc)
}
const waitFor = async (what, pred, ms) => {
  const t0 = Date.now()
  while (Date.now() - t0 < ms) {
    if (pred()) return true
    await sleep(20)
  }
  fail('waiting for ' + what)
  return false
}

gcsHeartbeat()
timers.push(setInterval(gcsHeartbeat, 500))
if (!await waitFor('our HEARTBEAT', () => seen.heartbeats.length > 0, 5000)) process.exit()
const hb0 = seen.heartbeats[0]
if (hb0.type !== 12 || hb0.sys !== 1) fail('HEARTBEAT type/sysid ' + hb0.type + '/' + hb0.sys)
console.log('first HEARTBEAT: type', hb0.type, 'base_mode', hb0.baseMode, 'custom_mode', hb0.customMode)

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
