#!/usr/bin/env python3
"""A rig client written from docs/bridge-protocol.md alone, with Python's standard library (socket,
struct, json, subprocess): no project code. It starts `phstudio rig-sim`, sends JSON and f64 commands
and checks the telemetry field by field. Exit 0 when every check passes.
   python3 tests/python/rig_client.py PATH/TO/phstudio"""
import json
import math
import socket
import struct
import subprocess
import sys
import time

MAGIC = 1346917204.0
MODES = {"idle": 0, "armed": 1, "run": 2, "hold": 3, "vent": 4, "estop": 5}


def check(cond, what):
    if not cond:
        print("FAIL:", what, file=sys.stderr)
        sys.exit(1)


def main():
    exe = sys.argv[1]
    rig = subprocess.Popen([exe, "rig-sim", "--bind", "127.0.0.1:0", "--robot", "finger", "--duration", "20"],
                           stdout=subprocess.PIPE, text=True)
    try:
        hello = json.loads(rig.stdout.readline())
        host, port = hello["listening"].rsplit(":", 1)
        addr = (host, int(port))
        channels = hello["channels"]
        check(channels == 1, "the finger has one channel")
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.settimeout(2.0)

        # json: a command, then telemetry answering it
        seq = 1
        for mode, p in [("armed", 0.0), ("run", 30000.0)]:
            cmd = {"type": "command", "seq": seq, "t": 0.01 * seq, "mode": mode, "pressures": [p]}
            s.sendto(json.dumps(cmd).encode("utf-8"), addr)
            data, _ = s.recvfrom(2048)
            check(len(data) <= 1472, "a datagram is at most 1472 bytes")
            t = json.loads(data.decode("utf-8"))
            check(t["type"] == "telemetry", "type is telemetry")
            check(t["ack"] == seq, "ack is the command's seq")
            check(isinstance(t["seq"], int) and t["seq"] >= 1, "seq is a positive integer")
            check(len(t["pressures"]) == channels, "one measured pressure per channel")
            check(len(t["bend"]) == 1, "one bend sensor per segment")
            check(len(t["markers"]) == 5 and all(len(m) == 3 for m in t["markers"]), "five markers [x, y, z]")
            check(all(math.isfinite(x) for m in t["markers"] for x in m), "finite markers")
            seq += 1
        last_seq = t["seq"]

        # the pressure rises toward the set-point (0.06 bar steps: 30 kPa is one of them)
        for _ in range(250):  # 0.5 s at 2 ms: the regulator's 30 ms lag is long past
            time.sleep(0.002)
            seq += 1
            s.sendto(json.dumps({"type": "command", "seq": seq, "t": 0.01 * seq, "mode": "run", "pressures": [30000.0]}).encode(), addr)
            t = json.loads(s.recvfrom(2048)[0])
        check(abs(t["pressures"][0] - 30000.0) < 1000.0, "the regulator reached the set-point: %r" % t["pressures"])
        check(t["seq"] > last_seq, "telemetry seq increases")
        tip, cluster = t["markers"][3], t["markers"][4]
        check(abs(math.dist(tip, cluster) - 0.01) < 0.003, "the tip cluster is 10 mm ahead of the tip")
        check(t["bend"][0] > 0.2, "the finger bends (about +z)")

        # f64: the same, as little-endian float64 vectors
        seq += 1
        s.sendto(struct.pack("<8d", MAGIC, 1, 1, seq, 5.0, MODES["run"], 1, 30000.0), addr)
        data, _ = s.recvfrom(2048)
        n = len(data) // 8
        v = struct.unpack("<%dd" % n, data)
        check(v[0] == MAGIC and v[1] == 1 and v[2] == 2, "f64 magic, version, kind 2")
        check(v[5] == seq, "f64 ack")
        n_p, n_b, n_f, n_m = (int(x) for x in v[6:10])
        check((n_p, n_b, n_f, n_m) == (1, 1, 0, 5), "f64 counts")
        check(len(data) == 8 * (11 + n_p + n_b + n_f + 3 * n_m), "f64 size from its counts")
        check(abs(v[11] - 30000.0) < 1000.0, "f64 pressure")

        # a malformed command is not answered
        s.sendto(b'{"type": "command", "seq": ', addr)
        s.settimeout(0.3)
        try:
            s.recvfrom(2048)
            check(False, "a malformed command was answered")
        except socket.timeout:
            pass

        # estop: the rig vents and says so
        seq += 1
        s.settimeout(2.0)
        s.sendto(json.dumps({"type": "command", "seq": seq, "t": 9.0, "mode": "estop", "pressures": [0.0]}).encode(), addr)
        t = json.loads(s.recvfrom(2048)[0])
        check("estop" in t["faults"], "estop reported: %r" % t["faults"])
        print("rig_client: every check passed (json and f64)")
    finally:
        rig.terminate()
        rig.wait(timeout=5)


if __name__ == "__main__":
    main()
