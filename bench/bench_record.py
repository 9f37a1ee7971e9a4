#!/usr/bin/env python3
"""How much `tire-bag record` keeps: 4 wheels x 1 kHz, every node topic plus the inputs.

    ROS_DOMAIN_ID=60 .venv/bin/python bench/bench_record.py [--duration 60] [--rate 1000]
                                                             [--storage mcap|sqlite3]

Starts tire_node (4 wheels at --rate Hz on the steady clock), a publisher of wheel states at
--rate Hz per wheel (tests/bag_flood.py, reliable) and `tire-bag record` of the node's topics
(inputs, wrench, contact_wrench, slip), for --duration s; then prints what record reported,
and checks the bag against the truth: every wheel state the publisher sent while recording,
and the node's outputs by their model-time stamps (one per tick; the node's own drops show as
gaps on its tick grid). Figures, not asserts: the machine is shared.
"""
import argparse
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
WHEELS = ["front_left", "front_right", "rear_left", "rear_right"]


def collect(proc):
    lines = []
    threading.Thread(target=lambda: lines.extend(proc.stdout), daemon=True).start()
    return lines


def wait_line(lines, text, timeout):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if any(text in x for x in list(lines)):
            return True
        time.sleep(0.05)
    return False


def cpu_s(pid: int) -> float:
    """CPU seconds (user + system) a process has used so far."""
    with open(f"/proc/{pid}/stat") as fh:
        fields = fh.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--rate", type=float, default=1000.0)
    ap.add_argument("--storage", default="mcap", choices=("mcap", "sqlite3"))
    ap.add_argument("--extra-topics", type=int, default=0, metavar="N",
                    help="N more wheel-state topics at --rate from a second publisher "
                         "(/wheels/w<i>/state): e.g. 12 gives the recorder the 16 x 1 kHz of "
                         "the target when the node cannot publish its outputs at 1 kHz")
    ap.add_argument("--stall", type=float, default=0.0, metavar="S",
                    help="fault injection: stop the recorder (SIGSTOP, all its threads) for S "
                         "seconds, as a machine that does not schedule it would")
    ap.add_argument("--stall-at", choices=("middle", "end"), default="middle",
                    help="end: SIGINT arrives while the recorder is stopped, so it must "
                         "write a backlog of S seconds after the signal")
    args = ap.parse_args()
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", PYTHONUNBUFFERED="1")
    py = sys.executable
    tmp = tempfile.mkdtemp(prefix="bench_record_")
    bag, sent_file = os.path.join(tmp, "rec"), os.path.join(tmp, "sent.txt")
    node = subprocess.Popen([py, "-m", "tire_model.ros.node", "--ros-args", "--params-file",
                             os.path.join(ROOT, "config", "car4.yaml"),
                             "-p", f"rate_hz:={args.rate:.1f}",
                             "-p", "input_reliability:=reliable"], env=env, cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    rec = subprocess.Popen([py, "-m", "tire_model.cli.bag", "record", bag, "--storage",
                            args.storage, "--discovery", "30"], env=env, cwd=ROOT,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    rec_lines = collect(rec)
    flood = subprocess.Popen([py, "-m", "tests.bag_flood", sent_file, "--wheels",
                              ",".join(WHEELS), "--rate", str(args.rate), "--duration",
                              str(args.duration + 30), "--reliable", "--wait-subscribers", "2"],
                             env=env, cwd=ROOT, stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True)
    flood_lines = collect(flood)
    floods = [flood]
    if args.extra_topics:
        floods.append(subprocess.Popen(
            [py, "-m", "tests.bag_flood", sent_file + ".extra", "--topics",
             str(args.extra_topics), "--rate", str(args.rate), "--duration",
             str(args.duration + 30), "--reliable"], env=env, cwd=ROOT,
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
    try:
        if not wait_line(flood_lines, "flood: publishing", 60):
            print("publisher never started:", "".join(flood_lines))
            return 1
        # 16 topics (+ extra) appear as the node and the publishers come up: wait until
        # record subscribed to all of them, and a second for the matching
        want = 16 + args.extra_topics
        deadline = time.monotonic() + 60
        while sum(" publisher(s)" in x for x in list(rec_lines)) < want and \
                time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(1.0)
        t0 = time.time_ns()
        cpu0 = {p: cpu_s(p.pid) for p in (rec, node, flood)}
        w0 = time.monotonic()
        if args.stall and args.stall_at == "middle":
            time.sleep(args.duration / 2)
            rec.send_signal(signal.SIGSTOP)
            time.sleep(args.stall)
            rec.send_signal(signal.SIGCONT)
            time.sleep(max(0.0, args.duration / 2 - args.stall))
        elif args.stall:
            time.sleep(max(0.0, args.duration - args.stall))
            rec.send_signal(signal.SIGSTOP)
            time.sleep(args.stall)
        else:
            time.sleep(args.duration)
        cpu = {p: (cpu_s(p.pid) - cpu0[p]) / (time.monotonic() - w0) for p in cpu0}
        t1 = time.time_ns()
        rec.send_signal(signal.SIGINT)
        if args.stall and args.stall_at == "end":
            rec.send_signal(signal.SIGCONT)
        rec.wait(120)
    finally:
        for p in (*floods, node):
            p.send_signal(signal.SIGINT)
        for p in (*floods, node, rec):
            try:
                p.wait(30)
            except subprocess.TimeoutExpired:
                p.kill()
    print("".join(x for x in rec_lines if "received" in x or "DROPPED" in x or "nothing" in x
                  or "LOST" in x))
    from rosbags.rosbag2 import Reader
    from tire_model.ros import bag_storage, cdr
    ts = bag_storage.typestore()
    sent = [int(x) for x in open(sent_file).read().split()]
    extra = ([int(x) for x in open(sent_file + ".extra").read().split()]
             if args.extra_topics else [])
    want = [s for s in sent if t0 <= s <= t1]     # sent while recording (before SIGINT)
    got_states, out_stamps = set(), {}
    with Reader(bag) as reader:
        for conn, _, raw in reader.messages():
            if conn.topic.endswith("/state"):
                got_states.add(cdr.decode_odometry(bytes(raw))[0])
            elif conn.topic.endswith(("/wrench", "/contact_wrench")):
                h = ts.deserialize_cdr(raw, conn.msgtype).header.stamp
                out_stamps.setdefault(conn.topic, []).append(h.sec * 10**9 + h.nanosec)
    want += [s for s in extra if t0 <= s <= t1]
    kept = sum(s in got_states for s in want)
    print(f"inputs: {kept} of {len(want)} wheel states sent while recording are in the bag "
          f"({len(want) - kept} lost)")
    # where they were lost: per wheel (the publisher sends the wheels round-robin), as runs
    # of consecutive messages, and when (seconds after the window opened)
    for i, w in enumerate(WHEELS):
        mine = sent[i::len(WHEELS)]
        runs, run = [], None
        for k, s in enumerate(mine):
            if s in got_states:
                run = None
            elif run is None:
                run = [k, k]
                runs.append(run)
            else:
                run[1] = k
        first = next((k for k, s in enumerate(mine) if s in got_states), None)
        desc = ", ".join(f"{(mine[a] - t0) / 1e9:+.3f} s x{b - a + 1}" for a, b in runs[:12])
        print(f"  {w}: sent {len(mine)}, in bag {sum(s in got_states for s in mine)}, first "
              f"kept #{first}; lost runs (time after window start x count): {desc}"
              + (f" ... ({len(runs)} runs)" if len(runs) > 12 else ""))
    period = int(round(1e9 / args.rate))
    for topic, st in sorted(out_stamps.items()):
        st = sorted(st)
        ticks = (st[-1] - st[0]) // period + 1 if st else 0
        print(f"{topic}: {len(st)} outputs over {ticks} ticks of the node's grid "
              f"({ticks - len(st)} ticks without an output: the node's or the recorder's)")
    print(f"CPU while recording, in cores: record {cpu[rec]:.2f}, tire_node {cpu[node]:.2f}, "
          f"publisher {cpu[flood]:.2f}; load average at the end {os.getloadavg()[0]:.1f}")
    print(f"machine shared; {args.duration:g} s at {args.rate:g} Hz, storage {args.storage}, "
          f"bag {bag}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
