#!/usr/bin/env python3
"""Soak test of the release binary: light requests must stay fast and error-free while heavy ones
saturate the work pool, some clients abandon heavy requests and hundreds of uploads stall.

It starts target/release/airdrop-planner on a free 127.0.0.1 port (default settings; arguments
after `--` and the AIRDROP_* environment pass through to it) and for --duration seconds runs:

- light clients: threads POSTing /v1/impact over keep-alive connections, each latency recorded;
- heavy clients: threads POSTing a Monte Carlo /v1/dispersion (a 9 km fall, 20,000 samples, about
  0.75 s on one core), enough to keep the heavy pool busy and its queue at times full (503s);
- abandoning clients: threads that send the heavy request on a raw socket and close it after
  0.5 to 1 s without reading the answer;
- stalled uploads: raw sockets that send a POST head with Content-Length: 300 and 5 body bytes,
  then nothing, reopened when the server closes them (408 after --upload-timeout).

It samples the server's VmRSS/VmHWM, waits 2.5 s after the clients stop, measures the server's CPU
use over 1 s, stops it with SIGTERM and prints a report. Exit code 1 if a light request got a 5xx
or a connection error, or the server did not exit 0. Traffic goes to 127.0.0.1 only.

    cargo build --release && python3 bench/soak.py                # 20 s, default settings
    python3 bench/soak.py --duration 30 -- --workers 1            # server arguments after --
    AIRDROP_WORK_QUEUE=4 python3 bench/soak.py --stalled 100
"""
import argparse
import collections
import http.client
import json
import os
import random
import selectors
import signal
import socket
import subprocess
import sys
import threading
import time
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BIN = ROOT / "target/release/airdrop-planner"
LIGHT = json.dumps({
    "release": {"position": {"up_m": 200}, "velocity": {"east_mps": 50}},
    "cargo": {"mass_kg": 10, "drag_coefficient": 1.05, "reference_area_m2": 0.09},
    "wind": {"east_mps": -3, "north_mps": 5},
}).encode()
HEAVY = json.dumps({
    "release": {"position": {"up_m": 9000}, "velocity": {"east_mps": 60}},
    "cargo": {"mass_kg": 100, "ballistic_coefficient_kg_m2": 100},
    "wind": {"layers": [
        {"up_m": 0, "speed_mps": 5, "from_deg": 270}, {"up_m": 2000, "speed_mps": 15, "from_deg": 250},
        {"up_m": 5000, "speed_mps": 30, "from_deg": 240}, {"up_m": 9000, "speed_mps": 45, "from_deg": 230}]},
    "uncertainty": {"wind_mps": 2, "release_timing_s": 0.3, "drag_coefficient_relative": 0.05},
    "method": "monte_carlo", "samples": 20000,
}).encode()


class Stats:
    """Counters shared by the client threads (under one lock)."""

    def __init__(self):
        self.lock = threading.Lock()
        self.light_ms, self.heavy_ms = [], []
        self.light, self.heavy, self.stalled = (collections.Counter() for _ in range(3))
        self.abandoned = self.stalled_opened = 0

    def add(self, counter, key, latencies=None, ms=None):
        with self.lock:
            counter[key] += 1
            if latencies is not None:
                latencies.append(ms)


def http_client(addr, path, body, stop, stats, counter, latencies, pause_after_503=0.0):
    """POST body to path over one keep-alive connection until stop; reconnect after an error."""
    conn = None
    while not stop.is_set():
        if conn is None:
            conn = http.client.HTTPConnection(*addr, timeout=30)
        start = time.perf_counter()
        try:
            conn.request("POST", path, body, {"Content-Type": "application/json"})
            response = conn.getresponse()
            response.read()
            ms = (time.perf_counter() - start) * 1000
            stats.add(counter, response.status, latencies if response.status == 200 else None, ms)
            if response.will_close:
                conn.close()
                conn = None
            if response.status == 503:
                time.sleep(pause_after_503)
        except (OSError, http.client.HTTPException) as error:
            stats.add(counter, f"error {type(error).__name__}")
            conn.close()
            conn = None
    if conn is not None:
        conn.close()


def abandoning_client(addr, stop, stats):
    """Send the heavy request on a raw socket, close it 0.5 to 1 s later without reading."""
    head = f"POST /v1/dispersion HTTP/1.1\r\nHost: soak\r\nContent-Type: application/json\r\n" \
           f"Content-Length: {len(HEAVY)}\r\n\r\n".encode()
    while not stop.is_set():
        try:
            with socket.create_connection(addr, timeout=10) as sock:
                sock.sendall(head + HEAVY)
                time.sleep(random.uniform(0.5, 1.0))
        except OSError:
            time.sleep(0.1)  # the server is gone: the light clients' errors tell
            continue
        with stats.lock:
            stats.abandoned += 1


def stalled_uploads(addr, count, stop, stats):
    """Keep count sockets each stuck in an upload; note what the server answers, reopen when closed."""
    stall = b"POST /v1/impact HTTP/1.1\r\nHost: soak\r\nContent-Type: application/json\r\n" \
            b"Content-Length: 300\r\n\r\n{\"rel"
    sel = selectors.DefaultSelector()

    def open_one():
        sock = socket.create_connection(addr, timeout=10)
        sock.sendall(stall)
        sock.setblocking(False)
        sel.register(sock, selectors.EVENT_READ, bytearray())
        with stats.lock:
            stats.stalled_opened += 1

    for _ in range(count):
        open_one()
    while not stop.is_set():
        for key, _ in sel.select(timeout=0.2):
            try:
                data = key.fileobj.recv(4096)
            except OSError:
                data = b""
            if data:
                key.data.extend(data)
                continue
            head = bytes(key.data).split(b"\r\n", 1)[0].split()
            stats.add(stats.stalled, int(head[1]) if len(head) > 1 else "closed without answer")
            sel.unregister(key.fileobj)
            key.fileobj.close()
            open_one()
    for key in list(sel.get_map().values()):
        key.fileobj.close()


def proc_status(pid):
    """VmRSS and VmHWM of the process, MB."""
    fields = dict(line.split(":", 1) for line in Path(f"/proc/{pid}/status").read_text().splitlines())
    return [int(fields[name].split()[0]) / 1024 for name in ("VmRSS", "VmHWM")]


def cpu_seconds(pid):
    """utime + stime of the process (fields 14 and 15 of /proc/PID/stat), seconds."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def percentile(sorted_values, p):
    return sorted_values[min(len(sorted_values) - 1, int(p / 100 * len(sorted_values)))] if sorted_values else float("nan")


def statuses(counter):
    return ", ".join(f"{key}: {n}" for key, n in sorted(counter.items(), key=lambda kv: str(kv[0]))) or "none"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, default=20, help="seconds of load (default 20)")
    parser.add_argument("--light", type=int, default=4, help="light client threads (default 4)")
    parser.add_argument("--heavy", type=int, default=16, help="heavy client threads (default 16)")
    parser.add_argument("--abandon", type=int, default=2, help="abandoning client threads (default 2)")
    parser.add_argument("--stalled", type=int, default=300, help="stalled upload sockets (default 300)")
    parser.add_argument("server_args", nargs="*", help="arguments for the server, after --")
    args = parser.parse_args()
    if not BIN.exists():
        sys.exit(f"{BIN} is missing: run cargo build --release")

    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        addr = probe.getsockname()
    out = ROOT / "target/bench-soak"
    out.mkdir(parents=True, exist_ok=True)
    log = open(out / "server.log", "wb")
    server = subprocess.Popen([BIN, "--bind", f"{addr[0]}:{addr[1]}", *args.server_args], stdout=log, stderr=log)
    base = f"http://{addr[0]}:{addr[1]}"
    for _ in range(100):
        try:
            urllib.request.urlopen(base + "/healthz", timeout=1).read()
            break
        except OSError:
            if server.poll() is not None:
                sys.exit(f"the server exited with {server.returncode}: see {out / 'server.log'}")
            time.sleep(0.1)

    stats, stop = Stats(), threading.Event()
    threads = [threading.Thread(target=target, args=target_args) for n, target, target_args in (
        (args.light, http_client, (addr, "/v1/impact", LIGHT, stop, stats, stats.light, stats.light_ms)),
        (args.heavy, http_client, (addr, "/v1/dispersion", HEAVY, stop, stats, stats.heavy, stats.heavy_ms, 0.5)),
        (args.abandon, abandoning_client, (addr, stop, stats)),
        (1, stalled_uploads, (addr, args.stalled, stop, stats))) for _ in range(n)]
    print(f"soak: {args.duration:g} s, {args.light} light, {args.heavy} heavy, {args.abandon} abandoning clients, "
          f"{args.stalled} stalled uploads; server {base} {' '.join(args.server_args) or '(defaults)'}", flush=True)
    for thread in threads:
        thread.start()
    deadline, peak_rss = time.monotonic() + args.duration, 0.0
    while time.monotonic() < deadline and server.poll() is None:
        peak_rss = max(peak_rss, proc_status(server.pid)[0])
        time.sleep(0.2)
    stop.set()
    drain_start = time.monotonic()
    for thread in threads:
        thread.join()
    drain_s = time.monotonic() - drain_start
    if server.poll() is not None:
        print(f"FAILED: the server exited with {server.returncode} during the soak: see {out / 'server.log'}")
        return 1
    peak_rss = max(peak_rss, proc_status(server.pid)[0])

    time.sleep(2.5)
    cpu_start, wall_start = cpu_seconds(server.pid), time.monotonic()
    time.sleep(1)
    cores_idle = (cpu_seconds(server.pid) - cpu_start) / (time.monotonic() - wall_start)
    hwm = proc_status(server.pid)[1]
    metrics = urllib.request.urlopen(base + "/metrics", timeout=5).read().decode()
    work = [line for line in metrics.splitlines() if line.startswith("work_")]
    server.send_signal(signal.SIGTERM)
    try:
        code = server.wait(timeout=60)
    except subprocess.TimeoutExpired:
        server.kill()
        code = server.wait()

    light, heavy = sorted(stats.light_ms), sorted(stats.heavy_ms)
    print(f"light requests: {sum(stats.light.values())} ({sum(stats.light.values()) / args.duration:.0f}/s); "
          "latency of the 200s ms: " + ", ".join(f"p{p} {percentile(light, p):.1f}" for p in (50, 90, 99))
          + f", max {percentile(light, 100):.1f}")
    print(f"light statuses: {statuses(stats.light)}")
    print(f"heavy statuses: {statuses(stats.heavy)}; latency of the 200s s: p50 {percentile(heavy, 50) / 1000:.2f}, "
          f"max {percentile(heavy, 100) / 1000:.2f}")
    print(f"abandoned heavy requests: {stats.abandoned}")
    print(f"stalled uploads: {stats.stalled_opened} opened, {stats.stalled[408]} got 408 "
          f"(answers: {statuses(stats.stalled)})")
    print(f"peak RSS: {hwm:.1f} MB (VmHWM; highest VmRSS sampled {peak_rss:.1f} MB)")
    print(f"clients stopped in {drain_s:.1f} s; server CPU 2.5 s after: {cores_idle:.2f} cores")
    print("work metrics at the end: " + ", ".join(work))
    print(f"server exit code after SIGTERM: {code} (log: {out / 'server.log'})")

    failures = [f"light {key}" for key in stats.light if isinstance(key, str) or key >= 500]
    if code != 0:
        failures.append(f"server exit code {code}")
    if failures:
        print("FAILED: " + ", ".join(failures))
        return 1
    print("soak: passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
