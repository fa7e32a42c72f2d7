// A QGroundControl-like connect, end to end against an independent MAVLink implementation (npm node-mavlink):
// HEARTBEAT (ArduSub identity) → AUTOPILOT_VERSION → the full parameter list (count and indices) → PARAM_READ
// by name and index → PARAM_SET that takes effect (a button reassigned, then pressed) and ones refused (out of
// range; structural while armed) → empty mission → home position → DO_SET_MODE and SET_MODE → arm →
// MANUAL_CONTROL buttons (lights, camera tilt, gain) seen in NAMED_VALUE_FLOAT → GLOBAL_POSITION_INT → a burst of
// unknown frames, then DISARM acknowledged within 100 ms → the parameters file holds the one change.
//
// usage: node mavlink_connect_e2e.mjs ROV_SIM REPO_ROOT OUT_DIR   (cwd must resolve node-mavlink)
import { createRequire } from 'node:module'
import { startRovSim } from './rov_sim_process.mjs'
import { groundStation } from './ground_station.mjs'
import { PassThrough } from 'node:stream'
import path from 'node:path'
import fs from 'node:fs'

const require = createRequire(process.cwd() + '/')
const { MavLinkPacketSplitter, MavLinkPacketParser, minimal, common, standard } =
  require('node-mavlink')
const REGISTRY = { ...minimal.REGISTRY, ...standard.REGISTRY, ...common.REGISTRY }

const [rovSim, root, out] = process.argv.slice(2).map((p) => path.resolve(p))
fs.mkdirSync(out, { recursive: true })
const paramsFile = path.join(out, 'params.parm')
// A vehicle that was given the default 3 s link timeout before (the scenario's is 1 s): the file's value wins,
// and a ground station heartbeating at 1 Hz, as QGroundControl does, is not lost.
fs.writeFileSync(paramsFile, 'FS_GCS_TIMEOUT 3\n')
const sleep = (ms) => new Promise((r) => setTimeout(r, ms))
const ctx = await startRovSim(rovSim, root, out + '/run', 'host_sim/scenarios/topside/mavlink.toml',
  ['--params', paramsFile, '--duration', '60'], 60000)
const { sim, sock, timers, port, fail: failAndClean, cleanup, watchdog } = ctx
if (!port) process.exit()
// Every failure ends the test (the socket is closed by then).
const fail = (msg) => {
  failAndClean(msg)
  process.exit(1)
}

const gs = groundStation({ ...ctx, fail }, require('node-mavlink'))
const { send, sendRaw, command } = gs
const gcsHeartbeat = gs.heartbeat

const seen = { heartbeats: [], acks: [], texts: [], versions: [], params: [], counts: [], homes: [], named: [],
  globals: [], locals: [], servos: [] }
const input = new PassThrough()
input.pipe(new MavLinkPacketSplitter()).pipe(new MavLinkPacketParser()).on('data', (packet) => {
  const clazz = REGISTRY[packet.header.msgid]
  if (!clazz) return
  const d = packet.protocol.data(packet.payload, clazz)
  const t = Date.now()
  if (clazz === minimal.Heartbeat) seen.heartbeats.push({ t, ...d })
  else if (clazz === common.CommandAck) seen.acks.push({ t, ...d })
  else if (clazz === common.StatusText) seen.texts.push({ t, text: d.text })
  else if (clazz === standard.AutopilotVersion) seen.versions.push(d)
  else if (clazz === common.ParamValue) seen.params.push({ t, ...d })
  else if (clazz === common.MissionCount) seen.counts.push(d)
  else if (clazz === common.HomePosition) seen.homes.push(d)
  else if (clazz === common.NamedValueFloat) seen.named.push({ t, name: d.name, value: d.value })
  else if (clazz === common.GlobalPositionInt) seen.globals.push({ t, ...d })
  else if (clazz === common.LocalPositionNed) seen.locals.push({ t, ...d })
  else if (clazz === common.ServoOutputRaw) seen.servos.push({ t, ...d })
})
sock.on('message', (m) => input.write(m))
await new Promise((r) => sock.bind(0, '127.0.0.1', r))

const waitFor = gs.waitFor
const paramSet = (id, value, type) => {
  const p = new common.ParamSet()
  p.targetSystem = 1
  p.targetComponent = 1
  p.paramId = id
  p.paramValue = value
  p.paramType = type
  return send(p)
}
const named = (name) => seen.named.filter((n) => n.name === name).at(-1)?.value

gcsHeartbeat()
timers.push(setInterval(gcsHeartbeat, 1000))
if (!await waitFor('our HEARTBEAT', () => seen.heartbeats.length > 0, 5000)) process.exit()
const hb0 = seen.heartbeats[0]
if (hb0.type !== 12 || hb0.autopilot !== 3) fail('HEARTBEAT type/autopilot ' + hb0.type + '/' + hb0.autopilot)

command(512, 148) // REQUEST_MESSAGE AUTOPILOT_VERSION
if (!await waitFor('AUTOPILOT_VERSION', () => seen.versions.length > 0, 2000)) process.exit()
const caps = BigInt(seen.versions[0].capabilities)
for (const [bit, name] of [[8192n, 'MAVLINK2'], [8n, 'COMMAND_INT'], [2n, 'PARAM_FLOAT'],
  [131072n, 'PARAM_ENCODE_C_CAST']]) if (!(caps & bit)) fail('AUTOPILOT_VERSION lacks ' + name)

// The parameter download.
const listAt = Date.now()
const rl = new common.ParamRequestList()
rl.targetSystem = 1
rl.targetComponent = 1
send(rl)
if (!await waitFor('PARAM_VALUE', () => seen.params.length > 0, 2000)) process.exit()
const count = seen.params[0].paramCount
if (!await waitFor('the full parameter list', () => new Set(seen.params.map((p) => p.paramIndex)).size === count,
  3000)) process.exit()
const list = seen.params.filter((p) => p.t >= listAt)
const listMs = Math.max(...list.map((p) => p.t)) - listAt
if (list.some((p) => p.paramCount !== count)) fail('param_count differs between PARAM_VALUEs')
if (list.length !== count) fail(list.length + ' PARAM_VALUEs for ' + count + ' parameters')
const byName = Object.fromEntries(list.map((p) => [p.paramId, p]))
if (Object.keys(byName).length !== count) fail('parameter names are not unique')
for (const [name, value, type] of [['JS_GAIN_DEFAULT', 0.5, 9], ['BTN0_FUNCTION', 0, 2], ['BTN14_FUNCTION', 32, 2],
  ['MOT_1_DIRECTION', 1, 2], ['FS_GCS_TIMEOUT', 3, 9], ['FS_GCS_SURF_S', 2, 9], ['SYSID_MYGCS', 255, 4]]) {
  const p = byName[name]
  if (!p) fail('no parameter ' + name)
  else if (Math.abs(p.paramValue - value) > 1e-6 || p.paramType !== type)
    fail(name + ' = ' + p.paramValue + ' type ' + p.paramType + ', expected ' + value + ' type ' + type)
}
console.log('parameters:', count, 'in', listMs, 'ms; indices 0 …', count - 1, 'each once')

// Read by name and by index.
const n0 = seen.params.length
const rr = new common.ParamRequestRead()
rr.targetSystem = 1
rr.targetComponent = 1
rr.paramId = 'JS_GAIN_MAX'
rr.paramIndex = -1
send(rr)
const rr2 = new common.ParamRequestRead()
rr2.targetSystem = 1
rr2.targetComponent = 1
rr2.paramId = ''
rr2.paramIndex = byName.ANGLE_MAX.paramIndex
send(rr2)
if (!await waitFor('PARAM_VALUE by name and by index', () => seen.params.length >= n0 + 2, 2000)) process.exit()
const reads = seen.params.slice(n0).map((p) => p.paramId + '=' + p.paramValue)
if (!reads.includes('JS_GAIN_MAX=1') || !reads.includes('ANGLE_MAX=2000')) fail('reads: ' + reads)

// PARAM_SET: button 0 (unassigned) becomes lights1_brighter (32): echoed, saved, and used below.
const echo = async (id, what) => {
  const from = seen.params.length
  if (!await waitFor(what, () => seen.params.slice(from).some((p) => p.paramId === id), 2000)) return null
  return seen.params.slice(from).find((p) => p.paramId === id).paramValue
}
let e = echo('BTN0_FUNCTION', 'PARAM_SET echo')
paramSet('BTN0_FUNCTION', 32, 2)
if ((await e) !== 32) fail('BTN0_FUNCTION not set')
e = echo('JS_GAIN_MAX', 'PARAM_SET refusal echo')
paramSet('JS_GAIN_MAX', 5, 9)
if ((await e) !== 1) fail('JS_GAIN_MAX out of range was taken')
if (!await waitFor('refusal STATUSTEXT', () => seen.texts.some((s) => /JS_GAIN_MAX refused/.test(s.text)), 2000))
  process.exit()

// Empty mission, home position.
const ml = new common.MissionRequestList()
ml.targetSystem = 1
ml.targetComponent = 1
send(ml)
command(410) // MAV_CMD_GET_HOME_POSITION
if (!await waitFor('MISSION_COUNT 0', () => seen.counts.some((c) => c.count === 0), 2000)) process.exit()
if (!await waitFor('HOME_POSITION', () => seen.homes.length > 0 &&
  seen.acks.some((a) => a.command === 410 && a.result === 0), 2000)) process.exit()

// Modes: DO_SET_MODE depth_hold, SET_MODE stabilize.
command(176, 1, 2)
if (!await waitFor('DO_SET_MODE ack', () => seen.acks.some((a) => a.command === 176 && a.result === 0), 2000))
  process.exit()
const sm = new common.SetMode()
sm.targetSystem = 1
sm.baseMode = 1
sm.customMode = 0
const smAt = Date.now()
send(sm)
if (!await waitFor('HEARTBEAT in stabilize', () => seen.heartbeats.some((h) => h.t > smAt && h.customMode === 0),
  2500)) process.exit()
// Motor test while disarmed: thruster 1 at 1600 us for 1 s, seen in SERVO_OUTPUT_RAW; then it stops by itself.
const testAt = Date.now()
command(209, 1, 1, 1600, 1, 1) // MAV_CMD_DO_MOTOR_TEST: thruster 1, MOTOR_TEST_THROTTLE_PWM, 1600 us, 1 s, 1 motor
if (!await waitFor('DO_MOTOR_TEST ack', () => seen.acks.some((a) => a.command === 209 && a.result === 0), 2000))
  process.exit()
if (!await waitFor('SERVO_OUTPUT_RAW servo1 1600', () => seen.servos.some((o) => o.t > testAt &&
  o.servo1Raw === 1600 && o.servo2Raw === 1500), 1500)) process.exit()
if (!await waitFor('thruster 1 back at 1500 after the test', () => seen.servos.some((o) => o.t > testAt + 1300 &&
  o.servo1Raw === 1500), 2500)) process.exit()
command(400, 1)
if (!await waitFor('ARM ack', () => seen.acks.some((a) => a.command === 400 && a.result === 0), 2000)) process.exit()

// Buttons: 0 twice (lights1_brighter, the new assignment), 10 (mount_tilt_up), 11 (gain_inc).
let buttons = 0
const manual = () => {
  const mc = new common.ManualControl()
  mc.target = 1
  mc.x = 0; mc.y = 0; mc.r = 0; mc.z = 500
  mc.buttons = buttons
  send(mc)
}
timers.push(setInterval(manual, 50))
for (const b of [0, 0, 10, 11]) {
  buttons = 1 << b
  await sleep(150)
  buttons = 0
  await sleep(150)
}
const nvAt = Date.now()
if (!await waitFor('NAMED_VALUE_FLOAT after the buttons', () => seen.named.some((n) => n.t > nvAt + 1100), 3000))
  process.exit()
const lights = named('Lights1'), tilt = named('CamTilt'), gain = named('PilotGain')
console.log('after the buttons: Lights1', lights, 'CamTilt', tilt, 'PilotGain', gain)
if (Math.abs(lights - 0.25) > 1e-6) fail('Lights1 ' + lights + ', expected 2 steps of 1/8')
if (Math.abs(tilt - 5) > 1e-6) fail('CamTilt ' + tilt + ', expected 5')
if (Math.abs(gain - 0.75) > 1e-6) fail('PilotGain ' + gain + ', expected 0.5 + (1 - 0.25) / 3')
if (!seen.texts.some((s) => s.text === '#Gain is 75%')) fail('no "#Gain is 75%" STATUSTEXT')

// RC_CHANNELS_OVERRIDE as the sticks (ArduSub's channel 5 forward): 1700 us for 2 s moves the vehicle forward.
for (const t of timers.splice(1)) clearInterval(t) // MANUAL_CONTROL stops; heartbeats go on
const x0 = seen.locals.at(-1).x
const rc = () => {
  const o = new common.RcChannelsOverride()
  o.targetSystem = 1
  o.targetComponent = 1
  for (let c = 1; c <= 8; ++c) o['chan' + c + 'Raw'] = c === 5 ? 1700 : c === 3 ? 1500 : 0
  send(o)
}
const rcTimer = setInterval(rc, 50)
timers.push(rcTimer)
await sleep(2000)
clearInterval(rcTimer)
const x1 = seen.locals.at(-1).x
console.log('RC_CHANNELS_OVERRIDE forward 1700 us for 2 s: x', x0.toFixed(3), '->', x1.toFixed(3), 'm')
if (!(x1 - x0 > 0.1)) fail('RC_CHANNELS_OVERRIDE did not move the vehicle forward: ' + (x1 - x0))

// A structural parameter while armed: refused, the value stays.
e = echo('MOT_1_DIRECTION', 'structural refusal echo')
paramSet('MOT_1_DIRECTION', -1, 2)
if ((await e) !== 1) fail('MOT_1_DIRECTION changed while armed')
// GLOBAL_POSITION_INT's relative_alt is minus the depth (mm): LOCAL_POSITION_NED's z of the same moment.
const g = seen.globals.at(-1)
const l = seen.locals.reduce((a, b) => (Math.abs(b.t - g.t) < Math.abs(a.t - g.t) ? b : a))
console.log('GLOBAL_POSITION_INT relative_alt', g.relativeAlt, 'mm; LOCAL_POSITION_NED z', l.z.toFixed(3), 'm')
if (Math.abs(g.relativeAlt + 1000 * l.z) > 30) fail('GLOBAL_POSITION_INT relative_alt ' + g.relativeAlt)

// A burst of frames of ids in no dialect, full of start markers, then DISARM: acknowledged within 100 ms.
const unknown = (id, k) => {
  const payload = Buffer.alloc(40, k % 2 ? 0xfd : 0xfe)
  const h = Buffer.from([0xfd, payload.length, 0, 0, k & 255, 255, 190, id & 255, (id >> 8) & 255, id >> 16])
  return Buffer.concat([h, payload, Buffer.from([0xfe, 0xfd])])
}
for (let k = 0; k < 150; ++k) await sendRaw(unknown(0x800000 + k * 7919, k))
const disarmAt = Date.now()
command(400, 0)
if (!await waitFor('DISARM ack', () => seen.acks.some((a) => a.command === 400 && a.t >= disarmAt), 1000))
  process.exit()
const disarmMs = seen.acks.find((a) => a.command === 400 && a.t >= disarmAt).t - disarmAt
console.log('DISARM acknowledged', disarmMs, 'ms after 150 unknown frames')
if (disarmMs > 100) fail('DISARM acknowledged after ' + disarmMs + ' ms')
if (seen.texts.some((s) => /link_lost/.test(s.text))) fail('link loss reported')

// The parameters file: what it had, and the one accepted change.
const saved = fs.readFileSync(paramsFile, 'utf8').split('\n').filter((l) => l && !l.startsWith('#'))
console.log('parameters file:', JSON.stringify(saved))
if (JSON.stringify(saved) !== JSON.stringify(['FS_GCS_TIMEOUT 3', 'BTN0_FUNCTION 32']))
  fail('parameters file ' + JSON.stringify(saved))

const exited = new Promise((resolve) => sim.on('exit', (code) => resolve(code)))
sim.kill('SIGINT')
const code = await Promise.race([exited, sleep(5000).then(() => null)])
if (code !== 130) fail('rov-sim exit ' + code + ' after SIGINT')
clearTimeout(watchdog)
cleanup()
console.log(process.exitCode ? 'FAILED' : 'PASS')
