# rov-can on real SocketCAN: `send --iface` frames captured by candump -L, decoded back by `rov-can decode`.
set -e
candump -L vcan0 > /tmp/rc.log &
dump=$!
sleep 0.3
rov-can send --iface vcan0 --node 10 --transfer-id 31 1000 -1000 8191 -8192 0 1 -1 4096
sleep 0.3
kill $dump
rov-can decode < /tmp/rc.log | tee /tmp/rc.txt
grep -q 'node 10 prio 8 tid 31 frames 3 RawCommand cmd=\[1000,-1000,8191,-8192,0,1,-1,4096\]' /tmp/rc.txt
echo "PASS rov-can.send_decode"
