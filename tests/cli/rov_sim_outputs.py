#!/usr/bin/env python3
"""rov-sim's outputs never lie (docs/README "How outputs report failure"): each case runs the real rov-sim.

  bad --out        a regular file as --out: exit 2 before anything flies (a 3000 s mission would take seconds)
  full disk        log.csv on /dev/full (ENOSPC): exit 1 naming the path and the reason, no "outputs:" line,
                   and the previous run's summary.json is gone
  diverged plant   a [truth] that makes the plant's state non-finite: exit 1, summary.json status "failed"
  SIGINT           a real-time run interrupted: exit 130, thrusters neutral, summary.json status "interrupted"
  quoted --out     a path with a quote and $(...) in it: plotted as one argument, nothing runs
  soak             memory flat in the mission's length: twice the mission, the same peak resident size

usage: rov_sim_outputs.py ROV_SIM REPO_ROOT WORK_DIR [sanitized]
(sanitized: an ASan build, whose shadow memory makes resident sizes meaningless: no soak)
"""
import json
import os
import shutil
import signal
import subprocess
import sys
import time

FAILURES = []


def check(cond, what, detail=""):
    print(("ok   " if cond else "FAIL ") + what + ("" if cond else "\n     " + detail))
    if not cond:
        FAILURES.append(what)


def run(rov_sim, args, root, timeout=120):
    t0 = time.monotonic()
    p = subprocess.run([rov_sim] + args, cwd=root, capture_output=True, text=True, timeout=timeout)
    return p, time.monotonic() - t0


def main():
    rov_sim, root, work = sys.argv[1:4]
    sanitized = len(sys.argv) > 4 and sys.argv[4] == "sanitized"
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    scenario = root + "/host_sim/scenarios/default_mission.toml"

    # bad --out: a file, refused before the flight.
    not_dir = work + "/not_a_folder"
    open(not_dir, "w").write("x")
    p, s = run(rov_sim, ["--scenario", scenario, "--out", not_dir, "--duration", "3000", "--no-plots", "-q"], root)
    check(p.returncode == 2, "bad --out: exit 2", "rc %d, stderr %r" % (p.returncode, p.stderr))
    check('--out = "%s": not a folder' % not_dir in p.stderr, "bad --out: names the option and path", p.stderr)
    check(s < 3.0, "bad --out: refused before flying (%.2f s)" % s)

    # The message blames what the user gave: --record-mag, not the scenario's key (the default mission with its
    # magnetometer taken out).
    no_mag = work + "/no_mag.toml"
    text = open(scenario).read().replace("magnetometer = true", "magnetometer = false", 1)
    text = text.replace('vehicle = "', 'vehicle = "' + root + "/", 1).replace('controller = "', 'controller = "' + root + "/", 1)
    open(no_mag, "w").write(text)
    p, _ = run(rov_sim, ["--scenario", no_mag, "--out", work + "/rm", "--record-mag", work + "/m.csv", "--no-plots",
                         "-q"], root)
    check(p.returncode == 2 and p.stderr.startswith('rov-sim: --record-mag = "%s/m.csv": the scenario' % work),
          "--record-mag without a magnetometer: blames the option", p.stderr)

    # full disk: log.csv is /dev/full; a stale summary.json from an earlier run must not survive.
    full = work + "/full"
    os.makedirs(full)
    os.symlink("/dev/full", full + "/log.csv")
    open(full + "/summary.json", "w").write('{"status":"complete","stale":true}\n')
    p, _ = run(rov_sim, ["--scenario", scenario, "--out", full, "--duration", "5", "--no-plots"], root)
    check(p.returncode == 1, "full disk: exit 1", "rc %d, stderr %r" % (p.returncode, p.stderr))
    check("cannot write %s/log.csv (No space left on device)" % full in p.stderr,
          "full disk: names the path and ENOSPC", p.stderr)
    check("outputs:" not in p.stdout, "full disk: no success line", p.stdout)
    check(not os.path.exists(full + "/summary.json"), "full disk: the earlier summary.json is gone")

    # diverged plant: 1e6 × the damping makes the 1 kHz integration blow up.
    diverge = work + "/diverge.toml"
    text = open(scenario).read().replace("[scenario]", "[truth]\ndamping_scale = 1e6\n\n[scenario]", 1)
    text = text.replace('vehicle = "', 'vehicle = "' + root + "/", 1).replace('controller = "', 'controller = "' + root + "/", 1)
    open(diverge, "w").write(text)
    out = work + "/diverged"
    p, _ = run(rov_sim, ["--scenario", diverge, "--out", out, "--duration", "5", "--no-plots", "-q"], root)
    check(p.returncode == 1, "diverged plant: exit 1", "rc %d, stderr %r" % (p.returncode, p.stderr))
    check("not finite" in p.stderr, "diverged plant: says the state is not finite", p.stderr)
    try:
        summary = json.load(open(out + "/summary.json"))
        check(summary["status"] == "failed" and "not finite" in summary["failure"]["why"],
              "diverged plant: summary status failed with the reason", json.dumps(summary)[:300])
    except (OSError, ValueError, KeyError) as e:
        check(False, "diverged plant: summary.json readable", repr(e))

    # SIGINT during a real-time run.
    out = work + "/interrupted"
    proc = subprocess.Popen([rov_sim, "--scenario", scenario, "--out", out, "--realtime", "--duration", "60",
                             "--no-plots", "-q"], cwd=root, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    time.sleep(4.0)  # armed by then (calibration 2 s)
    proc.send_signal(signal.SIGINT)
    try:
        o, e = proc.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
        o, e = proc.communicate()
    check(proc.returncode == 128 + signal.SIGINT, "SIGINT: exit 130", "rc %s, stderr %r" % (proc.returncode, e))
    try:
        summary = json.load(open(out + "/summary.json"))
        check(summary["status"] == "interrupted", "SIGINT: summary status interrupted", summary.get("status"))
        check(summary["duration_s"] == 60 and summary["loop"]["steps"] < 1000,
              "SIGINT: stopped early (%s steps)" % summary["loop"]["steps"])
        rows = open(out + "/log.csv").read().splitlines()
        t_last = float(rows[-1].split(",")[0])
        ev = summary["events"]
        check(ev and ev[-1]["event"] == "disarmed" and ev[-1]["t"] >= t_last - 1e-3,
              "SIGINT: shut down after the last step (thrusters neutral, disarmed)",
              str([(x["event"], x["t"]) for x in ev[-3:]]) + " last record t=%s" % t_last)
    except (OSError, ValueError, KeyError, IndexError) as ex:
        check(False, "SIGINT: outputs readable", repr(ex))

    # A quote and a command substitution in --out: one argument to the plot script, no shell.
    marker = work + "/pwned"
    out = work + "/it's $(touch " + marker + ")"
    p, _ = run(rov_sim, ["--scenario", scenario, "--out", out, "--duration", "2", "-q"], root)
    check(not os.path.exists(marker), "quoted --out: nothing ran")
    check(p.returncode == 0 and os.path.exists(out + "/summary.json"), "quoted --out: flown and written",
          "rc %d, stderr %r" % (p.returncode, p.stderr))

    # Soak: memory does not grow with the mission. Two missions longer than the records kept for the metrics
    # (at most 200 000, evenly spaced: every 2nd and every 4th step here, so both keep 200 000), one twice the
    # other, peak resident sizes compared (log.csv streamed to /dev/null: no disk).
    peaks = {}
    for d in (() if sanitized else (4000, 8000)):
        out = work + "/soak_%d" % d
        os.makedirs(out)
        os.symlink("/dev/null", out + "/log.csv")
        proc = subprocess.Popen([rov_sim, "--scenario", scenario, "--out", out, "--duration", str(d), "--no-plots",
                                 "-q"], cwd=root, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        _, status, usage = os.wait4(proc.pid, 0)
        peaks[d] = usage.ru_maxrss / 1024.0  # MiB
        summary = json.load(open(out + "/summary.json"))
        check(os.waitstatus_to_exitcode(status) == 0 and summary["loop"]["log_csv"]["records_written"] == d * 100,
              "soak %d s: every record streamed" % d, json.dumps(summary["loop"]["log_csv"]))
    if not sanitized:
        print("     peak resident: %.1f MiB (400k steps), %.1f MiB (800k steps)" % (peaks[4000], peaks[8000]))
        check(peaks[8000] - peaks[4000] < 8.0, "soak: flat memory (%.1f MiB more for twice the mission)"
              % (peaks[8000] - peaks[4000]))
        check(peaks[8000] < 200.0, "soak: under 200 MiB resident (%.1f MiB)" % peaks[8000])

    if FAILURES:
        print("%d failed: %s" % (len(FAILURES), ", ".join(FAILURES)))
        sys.exit(1)


if __name__ == "__main__":
    main()
