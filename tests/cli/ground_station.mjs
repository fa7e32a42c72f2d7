// The ground-station side the node MAVLink tests share: system 255 component 190 on the socket of a started
// rov-sim (rov_sim_process.mjs). send/sendRaw one frame a datagram, the GCS HEARTBEAT, COMMAND_LONG/COMMAND_INT
// with params 1-7, and waitFor (a predicate polled until a deadline; ctx.fail on timeout, saying what came).
export function groundStation(ctx, mavlink) {
  const { MavLinkProtocolV2, minimal, common } = mavlink
  const proto = new MavLinkProtocolV2(255, 190)
  let seq = 0
  const g = { proto }
  g.nextSeq = () => seq++ & 255
  g.sendRaw = (buf) => new Promise((r) => ctx.sock.send(buf, ctx.port, '127.0.0.1', r))
  g.send = (msg) => g.sendRaw(proto.serialize(msg, g.nextSeq()))
  g.heartbeat = () => {
    const hb = new minimal.Heartbeat()
    hb.type = 6 // MAV_TYPE_GCS
    hb.autopilot = 8 // MAV_AUTOPILOT_INVALID
    hb.baseMode = 0
    hb.customMode = 0
    hb.systemStatus = 4
    hb.mavlinkVersion = 3
    return g.send(hb)
  }
  const commandAs = (Clazz) => (cmd, ...params) => {
    const c = new Clazz()
    c.targetSystem = 1
    c.targetComponent = 1
    c.command = cmd
    params.forEach((p, i) => { c['_param' + (i + 1)] = p })
    return g.send(c)
  }
  g.command = commandAs(common.CommandLong)
  g.commandInt = commandAs(common.CommandInt)
  // What the diagnosis of a timeout needs: datagrams from the vehicle and the longest stall of this process's
  // event loop (a process without the CPU sees every deadline pass at once).
  const rx = { count: 0, lastMs: 0 }
  ctx.sock.on('message', () => { rx.count++; rx.lastMs = Date.now() })
  let tick = Date.now()
  let worstStallMs = 0
  const stallTimer = setInterval(() => {
    const now = Date.now()
    worstStallMs = Math.max(worstStallMs, now - tick - 10)
    tick = now
  }, 10)
  stallTimer.unref() // not in ctx.timers: the tests index those (the heartbeat's is the first)
  // A predicate polled until a deadline. At the deadline the datagrams already received get one more turn
  // (setImmediate runs after the poll phase), so a stall of this process is not taken for a silent vehicle.
  g.waitFor = async (what, pred, ms, pollMs = 10) => {
    const t0 = Date.now()
    const rx0 = rx.count
    while (Date.now() - t0 < ms) {
      if (pred()) return true
      await new Promise((r) => setTimeout(r, pollMs))
    }
    await new Promise((r) => setImmediate(r))
    if (pred()) return true
    timedOut(what, t0, rx0)
    return false
  }
  const timedOut = (what, t0, rx0) => {
    const since = rx.lastMs ? Date.now() - rx.lastMs + ' ms ago' : 'never'
    ctx.fail('waiting for ' + what + ' (' + (Date.now() - t0) + ' ms: ' + (rx.count - rx0) + ' datagrams from ' +
      'the vehicle meanwhile, the last ' + since + '; worst stall of this process ' + worstStallMs + ' ms)')
  }
  return g
}
