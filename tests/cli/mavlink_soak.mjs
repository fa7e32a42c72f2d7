// The ground-station soak (docs/pilot.md, "Soak"): node-mavlink as a ground station at the rates
// QGroundControl and MAVProxy use, against rov-sim --realtime --mavlink-port 0, for DURATION_S seconds:
// HEARTBEAT 1 Hz, MANUAL_CONTROL 25 Hz, REQUEST_DATA_STREAM at start, the parameter list every 60 s, a command
// every 2 s (arm, modes, disarm, requests) and 50 random frames per second of every message of six dialects and
// of ids in no dialect (mavlink_frames.mjs). Every command must be acknowledged (within 250 ms), every
// parameter list complete, and the vehicle must report no link loss (STATUSTEXT, and the run's summary.json).
// The vehicle's link timeout is the default 3 s (FS_GCS_TIMEOUT from a parameters file).
//
// usage: node mavlink_soak.mjs ROV_SIM REPO_ROOT OUT_DIR DURATION_S   (cwd must resolve node-mavlink)
import { createRequire } from 'node:module'
import { startRovSim } from './rov_sim_process.mjs'
import { groundStation } from './ground_station.mjs'
import { dialectFrames } from './mavlink_frames.mjs'
import { PassThrough } from 'node:stream'
import path from 'node:path'
import fs from 'node:fs'

const require = createRequire(process.cwd() + '/')
const mavlink = require('node-mavlink')
const { MavLinkPacketSplitter, MavLinkPacketParser, minimal, common } = mavlink
const dialects = ['minimal', 'standard', 'common', 'ardupilotmega', 'uavionix', 'icarous']
const REGISTRY = Object.assign({}, ...dialects.map((d) => mavlink[d].REGISTRY))

const args = process.argv.slice(2)
const [rovSim, root, out] = args.slice(0, 3).map((p) => path.resolve(p))
const durationS = Number(args[3] ?? 600)
fs.mkdirSync(out, { recursive: true })
const paramsFile = path.join(out, 'soak.parm')
fs.writeFileSync(paramsFile, 'FS_GCS_TIMEOUT 3\nFS_GCS_SURF_S 10\n')
const sleep = (ms) => new Promise((r) => setTimeout(r, ms))
const ctx = await startRovSim(rovSim, root, out + '/run', 'host_sim/scenarios/topside/mavlink.toml',
  ['--params', paramsFile, '--duration', String(durationS + 20)], (durationS + 60) * 1000)
const { sim, sock, timers, port, fail: failAndClean, cleanup, watchdog } = ctx
if (!port) process.exit()
const fail = (msg) => {
  failAndClean(msg)
  process.exit(1)
}

const gs = groundStation({ ...ctx, fail }, mavlink)
const { proto, send, sendRaw } = gs

const seen = { heartbeats: 0, acks: [], texts: [], params: [] }
const input = new PassThrough()
input.pipe(new MavLinkPacketSplitter()).pipe(new MavLinkPacketParser()).on('data', (packet) => {
  const clazz = REGISTRY[packet.header.msgid]
  if (!clazz) return
  const d = packet.protocol.data(packet.payload, clazz)
  if (clazz === minimal.Heartbeat) seen.heartbeats++
  else if (clazz === common.CommandAck) seen.acks.push({ t: Date.now(), command: d.command, result: d.result })
  else if (clazz === common.StatusText) seen.texts.push({ t: Date.now(), text: d.text })
  else if (clazz === common.ParamValue) seen.params.push({ t: Date.now(), index: d.paramIndex, count: d.paramCount })
})
sock.on('message', (m) => input.write(m))
await new Promise((r) => sock.bind(0, '127.0.0.1', r))

const gcsHeartbeat = gs.heartbeat
const manual = () => {
  const mc = new common.ManualControl()
  mc.target = 1
  mc.x = 0; mc.y = 0; mc.r = 0; mc.z = 500; mc.buttons = 0
  send(mc)
}
const { frames } = dialectFrames(REGISTRY, proto, [common.CommandLong, common.CommandInt, minimal.Heartbeat,
  common.ManualControl])
let frameIndex = 0
const noise = () => {
  for (let k = 0; k < 5; ++k) {
    const b = Buffer.from(frames[frameIndex++ % frames.length])
    if (b[0] === 0xfd) b[4] = gs.nextSeq()
    sendRaw(b)
  }
}
gcsHeartbeat()
timers.push(setInterval(gcsHeartbeat, 1000), setInterval(manual, 40), setInterval(noise, 100))
const t0 = Date.now()
// The first contact (the ground station heartbeats at 1 Hz meanwhile).
if (!await gs.waitFor('the first HEARTBEAT', () => seen.heartbeats > 0, 10000)) process.exit()
const rds = new common.RequestDataStream()
rds.targetSystem = 1
rds.targetComponent = 1
rds.reqStreamId = 0
rds.reqMessageRate = 4
rds.startStop = 1
send(rds)

const commands = [[400, 1, 0], [176, 1, 2], [176, 1, 0], [512, 148, 0], [400, 0, 0], [520, 1, 0]]
const latencies = []
let lists = 0
let k = 0
const end = Date.now() + durationS * 1000
await sleep(2000) // the estimator settles before arming is allowed
while (Date.now() < end) {
  if (k % 30 === 0) { // the parameter list, as a ground station re-reads it
    const from = seen.params.length
    const rl = new common.ParamRequestList()
    rl.targetSystem = 1
    rl.targetComponent = 1
    send(rl)
    await sleep(500)
    const got = seen.params.slice(from)
    const count = got[0]?.count ?? -1
    if (new Set(got.map((p) => p.index)).size !== count) fail('parameter list ' + lists + ' incomplete: ' + got.length)
    ++lists
  }
  const [cmd, p1, p2] = commands[k % commands.length]
  const n0 = seen.acks.length
  const sentAt = Date.now()
  gs.command(cmd, p1, p2)
  while (Date.now() - sentAt < 1000 && !seen.acks.slice(n0).some((a) => a.command === cmd)) await sleep(2)
  const a = seen.acks.slice(n0).find((x) => x.command === cmd)
  if (!a) fail('command ' + cmd + ' #' + k + ' never acknowledged')
  if (a.result !== 0) fail('command ' + cmd + ' #' + k + ' result ' + a.result + ': ' +
    seen.texts.slice(-3).map((s) => s.text).join(' | '))
  latencies.push(a.t - sentAt)
  if (seen.texts.some((s) => /link_lost/.test(s.text))) fail('link loss reported at ' + (Date.now() - t0) + ' ms')
  ++k
  await sleep(Math.max(0, 2000 - (Date.now() - sentAt)))
}
for (const t of timers) clearInterval(t)
timers.length = 0
latencies.sort((a, b) => a - b)
const p = (q) => latencies[Math.min(latencies.length - 1, Math.floor(q * latencies.length))]
console.log('soak', durationS, 's:', k, 'commands acknowledged (median', p(0.5), 'ms, p99', p(0.99), 'ms, max',
  latencies.at(-1), 'ms);', lists, 'complete parameter lists;', frameIndex, 'random frames;', seen.heartbeats,
  'vehicle HEARTBEATs; link-loss STATUSTEXT: 0')
if (latencies.at(-1) > 250) fail('a command was acknowledged after ' + latencies.at(-1) + ' ms')

const exited = new Promise((resolve) => sim.on('exit', (code) => resolve(code)))
sim.kill('SIGINT')
const code = await Promise.race([exited, sleep(10000).then(() => null)])
if (code !== 130) fail('rov-sim exit ' + code + ' after SIGINT')
const summary = JSON.parse(fs.readFileSync(out + '/run/summary.json', 'utf8'))
if (!Array.isArray(summary.events)) fail('summary.json has no events')
const lost = summary.events.filter((e) => /^link_lost/.test(e.event)).length
console.log('summary.json: link_lost events', lost)
if (lost !== 0) fail('the vehicle logged link_lost ' + lost + ' times')
clearTimeout(watchdog)
cleanup()
console.log(process.exitCode ? 'FAILED' : 'PASS')
