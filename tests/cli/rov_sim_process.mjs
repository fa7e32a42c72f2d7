// rov-sim as the vehicle of the node ground-station tests: started in real time with an ephemeral MAVLink port on
// loopback, its port read from the line it prints on stderr; fail() marks the test failed and cleans up.
import { spawn } from 'node:child_process'
import dgram from 'node:dgram'

export async function startRovSim(rovSim, root, out, scenario, extraArgs = [], timeoutMs = 40000) {
  const ctx = { timers: [], sock: dgram.createSocket('udp4'), port: 0 }
  ctx.sim = spawn(rovSim, ['--scenario', root + '/' + scenario, '--out', out, '--realtime', '--no-plots', '-q',
    '--mavlink-port', '0', ...extraArgs], { cwd: root, stdio: ['ignore', 'inherit', 'pipe'] })
  ctx.cleanup = () => {
    ctx.cleaningUp = true
    for (const t of ctx.timers) clearInterval(t)
    try { ctx.sock.close() } catch (e) {}
    if (ctx.sim.exitCode === null) ctx.sim.kill('SIGTERM')
  }
  ctx.fail = (msg) => {
    console.log('FAIL:', msg)
    process.exitCode = 1
    ctx.cleanup()
  }
  ctx.sim.on('error', (e) => ctx.fail('cannot start rov-sim: ' + e.message))
  ctx.watchdog = setTimeout(() => ctx.fail('timeout'), timeoutMs)
  // rov-sim's stderr is passed on (a sanitizer's report, a refusal), the port read from its first lines.
  ctx.port = await new Promise((resolve, reject) => {
    let buf = ''
    ctx.sim.stderr.on('data', (d) => {
      process.stderr.write(d)
      buf += d.toString()
      const m = buf.match(/mavlink on [0-9.]+:(\d+)\n/)
      if (m) resolve(Number(m[1]))
    })
    ctx.sim.on('exit', (code, signal) => {
      if (code !== 0 && code !== 130 && !ctx.cleaningUp) console.log('rov-sim exited', code, signal)
      reject(new Error('rov-sim exited ' + code + ': ' + buf))
    })
  }).catch((e) => { ctx.fail(e.message); return 0 })
  return ctx
}
