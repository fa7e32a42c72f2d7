// The inbound-parser stall, end to end against an independent MAVLink implementation (npm node-mavlink): a
// ground station on loopback sends, one datagram each as ground stations do, every message of common.xml,
// ardupilotmega.xml and the dialects they include that node-mavlink serialises (random field values, so the
// frames are full of 0xFD/0xFE bytes; MAVProxy's own PARAM_REQUEST_LIST ends in 0xFE), plus frames of ids in no
// dialect, then a DISARM or an ARM; the COMMAND_ACK must come back within 100 ms every time, and the
// vehicle must never see the link as lost while the ground station heartbeats at 1 Hz.
//
// usage: node mavlink_burst_e2e.mjs ROV_SIM REPO_ROOT OUT_DIR   (cwd must resolve node-mavlink)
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

const [rovSim, root, out] = process.argv.slice(2).map((p) => path.resolve(p))
const sleep = (ms) => new Promise((r) => setTimeout(r, ms))
const ctx = await startRovSim(rovSim, root, out, 'host_sim/scenarios/topside/mavlink.toml', ['--duration', '40'], 60000)
const { sim, sock, timers, port, fail, cleanup, watchdog } = ctx
if (!port) process.exit()

const gs = groundStation(ctx, mavlink)
const { proto, send, sendRaw, command } = gs

const seen = { heartbeats: [], acks: [], texts: [] }
const input = new PassThrough()
input.pipe(new MavLinkPacketSplitter()).pipe(new MavLinkPacketParser()).on('data', (packet) => {
  const clazz = REGISTRY[packet.header.msgid]
  if (!clazz) return
  const d = packet.protocol.data(packet.payload, clazz)
  if (clazz === minimal.Heartbeat) seen.heartbeats.push({ t: Date.now(), ...d })
  else if (clazz === common.CommandAck) seen.acks.push({ t: Date.now(), ...d })
  else if (clazz === common.StatusText) seen.texts.push({ t: Date.now(), text: d.text })
})
sock.on('message', (m) => input.write(m))
await new Promise((r) => sock.bind(0, '127.0.0.1', r))

const gcsHeartbeat = gs.heartbeat

const { frames: burstFrames, skipped } = dialectFrames(REGISTRY, proto, [common.CommandLong, common.CommandInt,
  minimal.Heartbeat])
const withMarkers = burstFrames.filter((b) => b.subarray(1).some((x) => x === 0xfd || x === 0xfe)).length
console.log('burst:', burstFrames.length, 'frames,', withMarkers, 'holding 0xFD/0xFE after the start;', skipped,
  'classes node-mavlink would not serialise')

gcsHeartbeat()
timers.push(setInterval(gcsHeartbeat, 1000))
const waitFor = (what, pred, ms) => gs.waitFor(what, pred, ms, 2)
if (!await waitFor('our HEARTBEAT', () => seen.heartbeats.length > 0, 5000)) process.exit()
await sleep(1500) // the estimator settles before arming is allowed

const latencies = []
const ackAfter = async (cmd, p1, label) => {
  const t0 = Date.now()
  const n0 = seen.acks.length
  await command(cmd, p1)
  if (!await waitFor(label + ' ack', () => seen.acks.slice(n0).some((a) => a.command === cmd), 3000)) return null
  const a = seen.acks.slice(n0).find((x) => x.command === cmd)
  latencies.push({ label, ms: a.t - t0, result: a.result })
  return a
}
if (!await ackAfter(400, 1, 'first ARM')) process.exit()
// The kernel drops datagrams a busy receiver has no buffer for (UDP RcvbufErrors): the burst is paced at about
// 10 000 frames/s, far above what a ground station sends, so that a loaded test machine does not lose the command.
const rcvbufErrors = () => {
  try {
    const lines = fs.readFileSync('/proc/net/snmp', 'utf8').split('\n').filter((l) => l.startsWith('Udp:'))
    const names = lines[0].split(/\s+/), values = lines[1].split(/\s+/)
    return Number(values[names.indexOf('RcvbufErrors')])
  } catch (e) { return NaN }
}
const rcv0 = rcvbufErrors()
for (let round = 0; round < 8 && !process.exitCode; ++round) {
  for (let i = 0; i < burstFrames.length; ++i) {
    const b = Buffer.from(burstFrames[i])
    if (b[0] === 0xfd) b[4] = gs.nextSeq()
    await sendRaw(b)
    if (i % 20 === 19) await sleep(2)
  }
  const arm = round % 2 === 1
  const a = await ackAfter(400, arm ? 1 : 0, (arm ? 'ARM' : 'DISARM') + ' after burst ' + round)
  if (!a) break
  if (a.result !== 0) fail(JSON.stringify(latencies.at(-1)) + ' not accepted; STATUSTEXT ' +
    seen.texts.map((s) => s.text).join(' | '))
  await sleep(300)
}
const worst = Math.max(...latencies.map((l) => l.ms))
console.log('UDP receive-buffer drops on this machine during the run:', rcvbufErrors() - rcv0)
console.log('COMMAND_ACK latencies ms:', latencies.map((l) => l.label + ' ' + l.ms).join(', '))
console.log('worst', worst, 'ms; STATUSTEXT:', seen.texts.map((s) => s.text).join(' | '))
if (worst > 100) fail('an ARM/DISARM was acknowledged after ' + worst + ' ms (limit 100)')
if (seen.texts.some((s) => /link_lost/.test(s.text))) fail('link loss reported while the ground station heartbeats')
clearTimeout(watchdog)
cleanup()
console.log(process.exitCode ? 'FAILED' : 'PASS')
