// The ground-station side the node MAVLink tests share: system 255 component 190 on the socket of a started
// rov-sim (rov_sim_process.mjs). send/sendRaw one frame a datagram, the GCS HEARTBEAT, COMMAND_LONG/COMMAND_INT
// with params 1-7, and waitFor (a predicate polled until a deadline; ctx.fail on timeout).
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
  g.waitFor = async (what, pred, ms, pollMs = 10) => {
    const t0 = Date.now()
    while (Date.now() - t0 < ms) {
      if (pred()) return true
      await new Promise((r) => setTimeout(r, pollMs))
    }
    ctx.fail('waiting for ' + what)
    return false
  }
  return g
}
