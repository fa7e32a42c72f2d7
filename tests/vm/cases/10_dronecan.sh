# DroneCAN over real SocketCAN (vcan0): driver frames captured by candump must equal dronecan_tx.expected byte for
# byte; then injected frames (valid, bad CRC, wrong toggle, malformed, error frames) are checked by the driver test.
set -e
candump -L vcan0 > /tmp/tx.log &
dump=$!
sleep 0.3
dronecan_vmtest tx
sleep 0.3
kill $dump
# -L lines are "(timestamp) vcan0 ID#DATA"; keep ID#DATA.
sed -e 's/^([^)]*) vcan0 //' /tmp/tx.log > /tmp/tx.txt
if ! diff -u dronecan_tx.expected /tmp/tx.txt; then
  echo "FAIL tx.frames_match_candump"
  exit 1
fi
echo "PASS tx.frames_match_candump ($(wc -l < /tmp/tx.txt) frames)"
dronecan_vmtest rx
