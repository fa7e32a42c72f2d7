# Host-in-the-loop over real SocketCAN: rov-sim's firmware drives its thrusters with the DroneCanEsc
# driver on one raw socket of vcan0; eight simulated ESC nodes answer on a second socket of vcan0 (the CAN core
# loops each frame to the other sockets, not to its sender). The plant moves only by the RawCommands the nodes
# decoded from vcan0, and the firmware knows its ESCs only from the Status frames they send back (no Status for
# 0.5 s marks a thruster failed). candump, an independent reader, counts both kinds of frame on the wire.
# Then the same checks on a run whose ESC nodes sit on vcan1 (none on the firmware's bus) must fail.
set -e
scenario=hil_can_report.toml
# Tolerances on the final pose: 0.05 m, 0.02 rad. The in-memory CAN run of this scenario (rov-sim --devices can)
# ends within 0.0051 m and 0.0004 rad of the set-point, ten times inside; without ESCs the vehicle stays at its
# start, 1-2 m (the step) away, twenty times outside.
tol_pos_m=0.05
tol_ang_rad=0.02

# value FILE DOF FIELD: one number of summary.json's "dof" table.
value() { grep -o "\"$2\":{[^}]*}" "$1" | head -n 1 | grep -o "\"$3\":[-0-9.eE+]*" | cut -d: -f2; }

# The scenario's set-point (summary.json's "target" is the last set-point, which a failsafe changes).
set_point=$(grep '^eta_d' $scenario | sed 's/^eta_d *= *//' | tr -d '[],')

# held DIR: 0 when every DoF ended within tolerance of the set-point and no failsafe or thruster failure occurred.
held() {
  s=$1/summary.json
  [ -f "$s" ] || { echo "  no $s"; return 1; }
  rc=0
  set -- $set_point
  for d in x y z phi theta psi; do
    f=$(value "$s" $d final)
    t=$1
    shift
    tol=$tol_pos_m
    case $d in phi | theta | psi) tol=$tol_ang_rad ;; esac
    if awk -v f="$f" -v t="$t" -v tol="$tol" 'BEGIN { e = f - t; if (e < 0) e = -e; exit !(f != "" && e <= tol) }'; then
      echo "  $d final $f target $t (|error| <= $tol)"
    else
      echo "  $d final $f target $t: |error| > $tol"
      rc=1
    fi
  done
  if grep -Eq '"event":"(failsafe|thruster_failed|thruster_failure_not_controllable)"' "$s"; then
    echo "  events: $(grep -Eo '"event":"[a-z_]*"' "$s" | sort | uniq -c | tr '\n' ' ')"
    rc=1
  fi
  return $rc
}

# frames LOG TYPE: candump -L lines whose 29-bit ID carries this 16-bit data type ID (bits 23..8, in hex).
frames() {
  awk -v t="$2" '{ split($3, a, "#"); if (length(a[1]) == 8 && toupper(substr(a[1], 3, 4)) == t) n++ } END { print n + 0 }' "$1"
}

# run NAME ARGS...: rov-sim with candump -L on vcan0 around it (8 MB receive buffer: no drops under TCG).
run() {
  name=$1
  shift
  candump -L -r 8388608 vcan0 > /tmp/$name.candump &
  dump=$!
  sleep 0.3
  t0=$(date +%s)
  rc=0
  rov-sim --scenario $scenario --out /tmp/$name --no-plots --devices can --can-iface vcan0 "$@" || rc=$?
  echo "  rov-sim exit $rc, $(($(date +%s) - t0)) s"
  sleep 0.3
  kill $dump
  wait $dump 2>/dev/null || true
  return $rc
}

duration_s=$(grep -o '^duration_s = [0-9.]*' $scenario | cut -d' ' -f3)
echo "hil_can: report set-point (LQI) over vcan0, $duration_s s fast-time"
run hil
raw=$(frames /tmp/hil.candump 0406)
status=$(frames /tmp/hil.candump 040A)
# What a complete run puts on the wire: a 3-frame RawCommand (8 ESCs) per 10 ms step, and from each of the 8
# nodes a 3-frame Status every 50 ms of simulated time (candump's 8 MB buffer drops none of them).
raw_min=$(awk -v d="$duration_s" 'BEGIN { print int(3 * 100 * d) }')
status_min=$(awk -v d="$duration_s" 'BEGIN { print int(8 * 3 * 20 * d) }')
echo "  candump: $raw RawCommand (1030) frames (>= $raw_min), $status Status (1034) frames (>= $status_min)"
fail=0
[ "$raw" -ge "$raw_min" ] || { echo "FAIL hil_can.raw_command_frames"; fail=1; }
[ "$status" -ge "$status_min" ] || { echo "FAIL hil_can.status_frames"; fail=1; }
if held /tmp/hil; then echo "PASS hil_can.setpoint_held"; else echo "FAIL hil_can.setpoint_held"; fail=1; fi

# The checks can fail: ESC nodes on vcan1, nothing answers on vcan0.
ip link add dev vcan1 type vcan && ip link set up vcan1
echo "hil_can: negative run, ESC nodes on vcan1"
run hil_no_esc --can-esc-iface vcan1 --duration 2 || true
status=$(frames /tmp/hil_no_esc.candump 040A)
if held /tmp/hil_no_esc || [ "$status" -ne 0 ]; then
  echo "FAIL hil_can.negative_detected (Status frames on vcan0: $status)"
  fail=1
else
  echo "PASS hil_can.negative_detected (no Status on vcan0, set-point not held)"
fi
exit $fail
