// Frames a ground station's neighbours might send: one of every message a node-mavlink registry serialises, with
// random field values, and three frames of ids in no dialect. Half of the integers are made of 0xFD/0xFE bytes
// (the start markers a naive parser trips on); a target or target_system field gets system 77, so no frame is a command
// for the vehicle. Used by cli.mavlink_burst_e2e and the soak (mavlink_soak.mjs).
let rng = 12345
const rand = () => ((rng = (rng * 1103515245 + 12345) & 0x7fffffff) / 0x7fffffff)
const intOf = (bits, signed) => {
  const b = Math.min(bits, 31)
  if (rand() < 0.5) {
    let v = 0
    for (let k = 0; k < Math.ceil(b / 8); ++k) v = v * 256 + (rand() < 0.5 ? 0xfd : 0xfe)
    v = v % 2 ** b
    return signed ? v - 2 ** (b - 1) : v
  }
  const r = Math.floor(rand() * 2 ** b)
  return signed ? r - 2 ** (b - 1) : r
}
const valueOf = (type) => {
  const t = type.replace(/\[\d+\]$/, '').replace('_mavlink_version', '')
  if (t === 'float' || t === 'double') return (rand() - 0.5) * 1e4
  if (t === 'char') return 'x'
  if (t === 'uint64_t') return BigInt(intOf(31, false)) * 0xfefdn
  if (t === 'int64_t') return BigInt(intOf(31, true)) * 0xfdfen
  const m = t.match(/^(u?)int(\d+)_t$/)
  return m ? intOf(Number(m[2]), m[1] !== 'u') : 0
}

/// { frames: [Buffer], skipped: classes node-mavlink would not serialise }; `except`: classes left out.
export function dialectFrames(registry, proto, except) {
  const frames = []
  let skipped = 0
  for (const clazz of Object.values(registry)) {
    if (except.includes(clazz)) continue
    try {
      const msg = new clazz()
      for (const f of clazz.FIELDS) {
        if (/^target(_system)?$/.test(f.source)) msg[f.name] = 77
        else if (/^char/.test(f.type)) msg[f.name] = 'burst\u00fd\u00fe'.slice(0, f.length)
        else if (f.length > 0) msg[f.name] = Array.from({ length: f.length }, () => valueOf(f.type))
        else msg[f.name] = valueOf(f.type)
      }
      frames.push(proto.serialize(msg, 0))
    } catch (e) {
      ++skipped
      if (process.env.ROV_VERBOSE) console.log(clazz.MSG_NAME, e.message)
    }
  }
  // Ids in no dialect, payloads full of start markers (a correct CRC cannot be made without CRC_EXTRA).
  for (const id of [3, 0xabcde, 0x12345]) {
    const b = Buffer.alloc(10 + 200 + 2, 0xfd)
    b[0] = 0xfd; b[1] = 200; b[2] = 0; b[3] = 0; b[4] = 0; b[5] = 255; b[6] = 190
    b[7] = id & 255; b[8] = (id >> 8) & 255; b[9] = id >> 16
    for (let i = 10; i < 210; i += 3) b[i] = 0xfe
    frames.push(b)
  }
  return { frames, skipped }
}
