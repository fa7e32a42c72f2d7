#!/usr/bin/env python3
"""End to end: rov-sim paced in real time serves the topside UDP command channel; this script is the topside.

It heartbeats, arms and sends a depth set-point (1 m -> 2 m), checks the state replies (armed, diving), then
stops every datagram and checks, from rov-sim's summary.json and log.csv, that the link-loss failsafe held the
pose for link_surface_s and then surfaced (host_sim/scenarios/topside/command_channel.toml: timeouts 1 s + 2 s).

usage: command_channel_e2e.py ROV_SIM REPO_ROOT OUT_DIR
"""
import csv
import json
import socket
import subprocess
import sys
import time


OUT = None


def fail(msg):
    print("FAIL:", msg)
    if OUT:  # the vehicle's own account: its events (rov-sim finishes its run on its own)
        try:
            time.sleep(0.1)
            ev = json.load(open(OUT + "/summary.json"))["events"]
            print("rov-sim events:", [(e["event"], round(e["t"], 2), e["detail"]) for e in ev])
        except (OSError, ValueError, KeyError):
            pass
    sys.exit(1)


def main():
    global OUT
    rov_sim, root, out = sys.argv[1:4]
    scenario = root + "/host_sim/scenarios/topside/command_channel.toml"
    proc = subprocess.Popen([rov_sim, "--scenario", scenario, "--out", out, "--realtime", "--no-plots", "-q",
                             "--command-port", "0"], cwd=root, stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stderr.readline()
        print(line.strip())
        if "command channel on" not in line:
            fail("no port announcement: " + line)
        port = int(line.strip().rsplit(":", 1)[1])
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.settimeout(1.0)
        addr = ("127.0.0.1", port)

        def send(obj):
            s.sendto((json.dumps(obj) + "\n").encode(), addr)
            reply = json.loads(s.recv(2048))
            state = json.loads(s.recv(2048)) if reply.get("ok") else None
            return reply, state

        reply, _ = send({"type": "setpoint", "eta_d": [0, 0, 0]})
        if reply != {"ok": False, "reason": "wrong_length", "field": "eta_d"}:
            fail("bad set-point not rejected: %r" % reply)
        reply, state = send({"type": "heartbeat", "seq": 1})
        if reply != {"ok": True, "type": "heartbeat", "seq": 1} or state["state"] != "disarmed":
            fail("heartbeat: %r %r" % (reply, state))
        send({"type": "setpoint", "eta_d": [0, 0, 2.0, 0, 0, 0]})
        send({"type": "arm"})
        t_start = time.monotonic()
        armed = False
        max_z = 0.0
        last = None
        while time.monotonic() - t_start < 5.0:  # heartbeats at 5 Hz
            _, state = send({"type": "heartbeat"})
            armed = armed or state["state"] == "armed"
            max_z = max(max_z, state["eta"][2])
            last = state
            time.sleep(0.2)
        print("last state before silence:", last)
        if not armed or last["state"] != "armed" or last["mode"] != "guided":
            fail("not armed in hold: %r" % last)
        if max_z < 1.7:
            fail("did not dive towards 2 m: max z %.3f" % max_z)
        t_silent = last["t"]
        # Silence: no datagram at all (any accepted datagram is a heartbeat).
        rc = proc.wait(timeout=30)
        if rc != 0:
            fail("rov-sim exit status %d: %s" % (rc, proc.stderr.read()))
    except SystemExit:
        OUT = out
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            pass
        fail("(see above)")
    finally:
        if proc.poll() is None:
            proc.kill()
    OUT = out
    summary = json.load(open(out + "/summary.json"))
    ev = {e["event"]: e["t"] for e in reversed(summary["events"])}
    print("events:", [(e["event"], round(e["t"], 2)) for e in summary["events"]])
    if "armed" not in ev or "link_lost" not in ev or "link_lost_surfacing" not in ev:
        fail("missing armed/link_lost/link_lost_surfacing events")
    # The last heartbeat reached the vehicle at about t_silent (the reply reports the step time before it).
    lost_after = ev["link_lost"] - t_silent
    if not 0.9 <= lost_after <= 1.4:
        fail("link_lost %.2f s after the last heartbeat, expected ~1 s" % lost_after)
    if abs(ev["link_lost_surfacing"] - ev["link_lost"] - 2.0) > 0.05:
        fail("surface %.2f s after link_lost, expected 2 s" % (ev["link_lost_surfacing"] - ev["link_lost"]))
    rows = list(csv.DictReader(open(out + "/log.csv")))
    hold = [r for r in rows if ev["link_lost"] + 0.05 < float(r["t"]) < ev["link_lost_surfacing"] - 0.05]
    z_hold = [float(r["z"]) for r in hold]
    z_lost = z_hold[0] if z_hold else 0.0
    # The hold point is the pose at link loss; the vehicle may still be settling from the dive.
    if not hold or any(r["mode"] != "failsafe" for r in hold) or max(abs(z - z_lost) for z in z_hold) > 0.1:
        fail("not holding between link_lost and link_lost_surfacing: z %.3f..%.3f" % (min(z_hold), max(z_hold)))
    z_end = float(rows[-1]["z"])
    print("hold z %.3f..%.3f m, end z %.3f m (t=%s)" % (min(z_hold), max(z_hold), z_end, rows[-1]["t"]))
    if z_end > z_lost - 0.8:
        fail("did not surface: z %.3f at the end, %.3f when the link was lost" % (z_end, z_lost))
    print("PASS")


if __name__ == "__main__":
    main()
