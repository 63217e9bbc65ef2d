#!/usr/bin/env python3
"""The targets of the work-budget issue, measured against the release binary with its defaults.

Each of the three findings that used to deny service, and the memory of the largest answers the
default budgets allow, in one run (standard library only; traffic to 127.0.0.1 only):

1. stalled uploads: 800 connections send a POST head and 5 bytes of a 300-byte body, then
   nothing; meanwhile 50 legitimate impacts are timed (target: 200 within 1 s, aim 50 ms);
2. abandoned work: 12 Monte Carlo runs of a 9 km fall whose clients hang up after 1 s; 2.5 s
   later the server's CPU use over 1 s (target < 0.3 cores) and a 1,000-sample Monte Carlo of
   the seed drop (target: 200 within 2 s);
3. amplification: 1,000 trajectory items of 10,000 points each (target: refused, or answered
   with the server's peak RSS under 300 MB);
4. memory: the server's peak RSS after the largest answers the default budgets allow.

    cargo build --release && python3 bench/findings.py
"""
import http.client
import json
import socket
import subprocess
import sys
import time

BIN = "target/release/airdrop-planner"
SEED = {"release": {"position": {"up_m": 200}, "velocity": {"east_mps": 50}},
        "cargo": {"mass_kg": 10, "drag_coefficient": 1.05, "reference_area_m2": 0.09},
        "wind": {"east_mps": -3, "north_mps": 5}}
LONG_FALL = {"release": {"position": {"up_m": 9000}, "velocity": {"east_mps": 60}},
             "cargo": {"mass_kg": 100, "ballistic_coefficient_kg_m2": 100},
             "wind": {"layers": [{"up_m": 0, "speed_mps": 5, "from_deg": 270},
                                 {"up_m": 2000, "speed_mps": 15, "from_deg": 250},
                                 {"up_m": 5000, "speed_mps": 30, "from_deg": 240},
                                 {"up_m": 9000, "speed_mps": 45, "from_deg": 230}]}}
UNCERTAINTY = {"wind_mps": 2, "release_timing_s": 0.3, "drag_coefficient_relative": 0.05}


def monte_carlo(scenario, samples, **more):
    return dict(scenario, uncertainty=UNCERTAINTY, method="monte_carlo", samples=samples, **more)


class Server:
    def __init__(self):
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            self.port = s.getsockname()[1]
        self.process = subprocess.Popen([BIN, "--bind", f"127.0.0.1:{self.port}", "--log-level", "warn"],
                                        stdout=subprocess.DEVNULL)
        for _ in range(100):
            try:
                self.post("/healthz", None)
                return
            except OSError:
                time.sleep(0.05)
        raise SystemExit("the server did not start")

    def post(self, path, body, accept=None):
        connection = http.client.HTTPConnection("127.0.0.1", self.port, timeout=60)
        headers = {"content-type": "application/json"} | ({"accept": accept} if accept else {})
        started = time.perf_counter()
        if body is None:
            connection.request("GET", path)
        else:
            connection.request("POST", path, json.dumps(body), headers)
        response = connection.getresponse()
        data = response.read()
        connection.close()
        return response.status, data, time.perf_counter() - started

    def raw(self, data):
        connection = socket.create_connection(("127.0.0.1", self.port))
        connection.sendall(data)
        return connection

    def status(self, key):
        for line in open(f"/proc/{self.process.pid}/status"):
            if line.startswith(key):
                return int(line.split()[1]) / 1024

    def cpu_s(self):
        fields = open(f"/proc/{self.process.pid}/stat").read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / 100

    def stop(self):
        self.process.terminate()
        return self.process.wait(30)


def head(path, length):
    return (f"POST {path} HTTP/1.1\r\nHost: t\r\nContent-Type: application/json\r\n"
            f"Content-Length: {length}\r\n\r\n").encode()


def stalled_uploads(server):
    stalled = [server.raw(head("/v1/impact", 300) + b'{"rel') for _ in range(800)]
    time.sleep(0.2)
    latencies = []
    for _ in range(50):
        status, _, seconds = server.post("/v1/impact", SEED)
        assert status == 200, status
        latencies.append(seconds * 1000)
    latencies.sort()
    print(f"1. with 800 stalled uploads: 50 impacts answered 200, p50 {latencies[24]:.2f} ms, "
          f"max {latencies[-1]:.2f} ms (target 1 s, aim 50 ms)")
    for connection in stalled:
        connection.close()


def abandoned_work(server):
    body = json.dumps(monte_carlo(LONG_FALL, 30_000)).encode()
    clients = [server.raw(head("/v1/dispersion", len(body)) + body) for _ in range(12)]
    time.sleep(1)
    for client in clients:
        client.close()
    time.sleep(2.5)
    before = server.cpu_s()
    time.sleep(1)
    cores = server.cpu_s() - before
    status, _, seconds = server.post("/v1/dispersion", monte_carlo(SEED, 1000))
    _, metrics, _ = server.post("/metrics", None)
    work = [line for line in metrics.decode().splitlines() if line.startswith("work_") and "_total " in line]
    print(f"2. 2.5 s after 12 abandoned Monte Carlo runs: {cores:.2f} cores (target < 0.3); then a 1,000-sample "
          f"Monte Carlo: {status} in {seconds * 1000:.0f} ms (target 2 s); {', '.join(work)}")


def amplification(server):
    items = [{"kind": "trajectory", "request": dict(LONG_FALL, sampling={"points": 10_000})}] * 1000
    status, data, seconds = server.post("/v1/batch", {"items": items})
    detail = json.loads(data).get("detail", "")
    print(f"3. 1,000 x 10,000-point trajectories: {status} in {seconds * 1000:.0f} ms ({detail[:70]}...), "
          f"peak RSS {server.status('VmHWM:'):.1f} MB (target 300 MB)")


def largest_answers(server):
    # 200,000 output points: 20 trajectories of 10,000 samples, as one JSON document and streamed.
    items = [{"kind": "trajectory", "request": dict(SEED, sampling={"points": 10_000})}] * 20
    for accept in [None, "application/x-ndjson"]:
        status, data, _ = server.post("/v1/batch", {"items": items}, accept)
        print(f"4. 200,000 trajectory points in a batch ({accept or 'application/json'}): {status}, "
              f"{len(data) / 1e6:.1f} MB, peak RSS so far {server.status('VmHWM:'):.1f} MB")
    status, data, _ = server.post("/v1/dispersion", monte_carlo(SEED, 100_000, keep_points=10_000))
    print(f"4. 100,000 Monte Carlo samples, 10,000 kept: {status}, {len(data) / 1e6:.1f} MB, "
          f"peak RSS so far {server.status('VmHWM:'):.1f} MB")


def main():
    server = Server()
    try:
        print(f"idle RSS {server.status('VmRSS:'):.1f} MB")
        stalled_uploads(server)
        abandoned_work(server)
        amplification(server)
        largest_answers(server)
    finally:
        code = server.stop()
    print(f"server exit code {code}")
    return 0 if code == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
