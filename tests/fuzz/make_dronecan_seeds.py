#!/usr/bin/env python3
"""Writes the dronecan fuzz target's seed corpus (record format in dronecan_fuzz.cpp): ESC Status transfers
for ESCs 0..7 as the driver expects them, the codec test's frames, and a few broken sequences."""
import pathlib
import struct
import sys

ESC_STATUS_ID, ESC_STATUS_SIG = 1034, 0xA9AF28AEA2FBB254
RAW_COMMAND_ID, RAW_COMMAND_SIG = 1030, 0x217F5C87D7EC951D


def crc16(data, crc=0xFFFF):
    for b in data:
        crc ^= b << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
    return crc


def pack(fields):
    """DSDL bit packing: each value's little-endian bytes, last partial byte keeps its low bits, MSB first."""
    bits = []
    for value, n in fields:
        value &= (1 << n) - 1
        for i in range(0, n, 8):
            w = min(8, n - i)
            byte = (value >> i) & ((1 << w) - 1)
            bits += [(byte >> b) & 1 for b in range(w - 1, -1, -1)]
    bits += [0] * (-len(bits) % 8)
    return bytes(int("".join(map(str, bits[i:i + 8])), 2) for i in range(0, len(bits), 8))


def half(x):
    return struct.unpack("<H", struct.pack("<e", x))[0]


def status(err, volt, amp, kelvin, rpm, power, index):
    return pack([(err, 32), (half(volt), 16), (half(amp), 16), (half(kelvin), 16), (rpm, 18), (power, 7),
                 (index, 5)])


def frames(type_id, sig, node, prio, payload, tid):
    can_id = (prio << 24) | (type_id << 8) | node
    if len(payload) <= 7:
        return [(can_id, payload + bytes([0xC0 | tid]))]
    crc = crc16(struct.pack("<Q", sig) + payload)
    stream = struct.pack("<H", crc) + payload
    out, toggle = [], 0
    chunks = [stream[i:i + 7] for i in range(0, len(stream), 7)]
    for i, c in enumerate(chunks):
        tail = (0x80 if i == 0 else 0) | (0x40 if i == len(chunks) - 1 else 0) | (toggle << 5) | tid
        out.append((can_id, c + bytes([tail])))
        toggle ^= 1
    return out


def record(dt_ms, can_id, data, flags=0):
    data = bytes(data)
    return struct.pack("<HIB", dt_ms, can_id, flags | (len(data) << 4)) + data.ljust(8, b"\0")


def cansend(s):
    i, d = s.split("#")
    return int(i, 16), bytes.fromhex(d)


assert status(123456, 16.5, -2.25, 300.0, -4321, 55, 3).hex() == "40e20100204c80c0b05c1fefdb8c"
out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "corpus/dronecan")
out.mkdir(parents=True, exist_ok=True)
seeds = {}
# One healthy round: every ESC answers, armed (flag 8 on the first frame), 10 ms apart.
rec, tid = b"", 0
for k in range(8):
    for j, (i, d) in enumerate(frames(ESC_STATUS_ID, ESC_STATUS_SIG, 20 + k, 16,
                                      status(10 * k, 16.0, 1.5, 300.0, 1000 * k, 40, k), tid)):
        rec += record(10 if j == 0 else 0, i, d, 8 if (k == 0 and j == 0) else 0)
seeds["status_all_escs"] = rec
# Error counter growing fast on ESC 2 (latches failed), then silence (status timeout).
rec = record(0, 0, b"", 8)
for n in range(4):
    for j, (i, d) in enumerate(frames(ESC_STATUS_ID, ESC_STATUS_SIG, 22, 16,
                                      status(1000 * n, 16.0, 1.5, 300.0, 500, 40, 2), n)):
        rec += record(600 if j == 0 else 0, i, d)
rec += record(2500, 0x10000000, b"\x00")
seeds["status_error_growth"] = rec
# The codec test's vectors: Status from node 42, RawCommand from node 10.
seeds["codec_vectors"] = b"".join(record(1, *cansend(s)) for s in [
    "10040A2A#252140E201002087", "10040A2A#4C80C0B05C1FEF27", "10040A2A#DB8C47",
    "0804060A#8E47E80C63CFF79F", "0804060A#C0200000040FFF3F", "0804060A#C0105F", "1801550A#100E000055EFBEC4"])
# Broken: bad CRC, wrong toggle, empty frame, RTR, error frame, standard ID, missing end then a new start.
seeds["broken"] = b"".join([
    record(1, *cansend("10040A2A#252140E201002088")), record(0, *cansend("10040A2A#4C80C0B05C1FEE28")),
    record(0, *cansend("10040A2A#DB8C48")), record(1, *cansend("10040A2A#252140E201002087")),
    record(0, *cansend("10040A2A#4C80C0B05C1FEF07")), record(1, 0x10040A2A, b""),
    record(1, 0x10040A2A, b"\xAA\xBB\x8A", 0x02), record(1, 0x10040A2A, b"\x01", 0x04),
    record(1, 0x123, b"\xC0", 0x01), record(1, *cansend("10040A2A#252140E201002087")),
    record(3000, *cansend("10040A2A#4C80C0B05C1FEF27"))])
for name, data in seeds.items():
    (out / name).write_bytes(data)
