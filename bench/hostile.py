#!/usr/bin/env python3
"""Hostile clients (issue 25): what one client does with its connections must not cost the others
their service. For each attack, a fresh release binary (default settings; arguments after `--`
pass through) on a free 127.0.0.1 port, the attackers in a process of their own connecting from
127.0.0.2, and meanwhile, from 127.0.0.1, a light client (POST /v1/impact on a keep-alive
connection, back to back) and a probe (GET /healthz on a new connection every 100 ms with a 1 s
timeout, as the kubelet does). Bounded in time (--duration per attack) and count, loopback only.

Attacks (--attack NAME, repeatable; all by default):

- uploads:        16 connections declare Content-Length: 4194304 on /v1/batch, send 1 byte and
                  wait; they reconnect when answered (408 at the upload deadline);
- uploads-filled: the same, but each sends 4 MiB less one byte before it stalls;
- heads:          1,020 connections send an unfinished head of up to 400 KB, reconnecting 1 s
                  after the server closes them;
- gzip:           2 clients fetch a batch of 20 trajectories of 10,000 points (a 4.6 KB request,
                  a 52 MB answer) with Accept-Encoding: gzip, read it all, and again;
- slow-heads:     1,100 connections send a head a byte a second, reconnecting 0.1 s after the
                  server closes them;
- tls-handshakes: the server with TLS (a certificate made with openssl), 1,100 connections that
                  never send their handshake, reconnecting 0.1 s after the server closes them; the
                  light client and the probe speak HTTPS;
- non-readers:    7 clients send the gzip attack's batch (no gzip) and never read the answer;
                  each closes after 12 s and sends it again.

For each: the light client's statuses and latency (p50, p99, max), the probe's, what the
attackers saw, and the server's peak RSS (VmHWM). Targets: every light request 200 with p99
under --p99-target-ms (50), every probe 200, peak RSS under --rss-target-mb (200). Exit code 1
if a target is missed, or the server did not exit 0 on SIGTERM.

    cargo build --release && python3 bench/hostile.py
    python3 bench/hostile.py --duration 4 --attack heads --attack slow-heads
    python3 bench/hostile.py --bin /tmp/old/airdrop-planner    # another build, same attacks
"""
import argparse
import collections
import http.client
import json
import multiprocessing
import os
import resource
import selectors
import signal
import socket
import ssl
import subprocess
import sys
import threading
import time
from pathlib import Path

from soak import ROOT, LIGHT, percentile, proc_status, statuses

ATTACKER = "127.0.0.2"
SEED = {"release": {"position": {"up_m": 200}, "velocity": {"east_mps": 50}},
        "cargo": {"mass_kg": 10, "drag_coefficient": 1.05, "reference_area_m2": 0.09},
        "wind": {"east_mps": -3, "north_mps": 5}}
BATCH = json.dumps({"items": [{"kind": "trajectory", "request": dict(SEED, sampling={"points": 10_000})}] * 20}).encode()


def post_head(path, length, extra=""):
    return (f"POST {path} HTTP/1.1\r\nHost: hostile\r\nContent-Type: application/json\r\n{extra}"
            f"Content-Length: {length}\r\n\r\n").encode()


def connect(addr, timeout=10, receive_buffer=None):
    sock = socket.socket()
    sock.settimeout(timeout)
    if receive_buffer:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, receive_buffer)
    sock.bind((ATTACKER, 0))
    sock.connect(addr)
    return sock


class Held:
    """Attack sockets in one loop: each sends the chunks of its script (each chunk with the pause
    that follows it) as the socket takes them, records what the server answers, and is opened
    again `delay` seconds after the server closes it."""

    def __init__(self, addr, count, script, delay, seen, stop):
        self.addr, self.script, self.delay, self.seen, self.stop = addr, script, delay, seen, stop
        self.sel, self.reopen = selectors.DefaultSelector(), []
        for _ in range(count):
            self.open()

    def open(self):
        try:
            sock = connect(self.addr)
        except OSError:
            self.seen["connect failed"] += 1
            self.reopen.append(time.monotonic() + self.delay)
            return
        sock.setblocking(False)
        self.sel.register(sock, selectors.EVENT_READ, {"todo": self.script(), "chunk": None, "answer": b"", "next": 0.0})
        self.seen["opened"] += 1

    def close(self, sock, state):
        line = state["answer"].split(b"\r\n", 1)[0].split()
        self.seen[line[1].decode() if len(line) > 1 else "closed without answer"] += 1
        self.sel.unregister(sock)
        sock.close()
        self.reopen.append(time.monotonic() + self.delay)

    def send(self, sock, state, now):
        """Sends what is due; False if the server closed the socket."""
        while state["todo"] is not None and state["next"] <= now:
            if state["chunk"] is None:
                try:
                    state["chunk"], state["pause"] = next(state["todo"])
                except StopIteration:
                    state["todo"] = None
                    break
            try:
                state["chunk"] = state["chunk"][sock.send(state["chunk"]):]
            except BlockingIOError:
                break
            except OSError:
                return False
            if state["chunk"]:
                break
            state["chunk"], state["next"] = None, now + state["pause"]
        return True

    def run(self):
        while not self.stop.is_set():
            now = time.monotonic()
            while self.reopen and self.reopen[0] <= now:
                self.reopen.pop(0)
                self.open()
            for key, _ in self.sel.select(timeout=0.05):
                try:
                    data = key.fileobj.recv(65536)
                except OSError:
                    data = b""
                if data:
                    key.data["answer"] += data[:200]
                else:
                    self.close(key.fileobj, key.data)
            now = time.monotonic()
            for key in list(self.sel.get_map().values()):
                if not self.send(key.fileobj, key.data, now):
                    self.close(key.fileobj, key.data)
        for key in list(self.sel.get_map().values()):
            key.fileobj.close()


def uploads(addr, stop, seen, sent):
    """16 uploads declaring a whole batch, `sent` bytes of it sent."""
    def script():
        yield post_head("/v1/batch", 4194304), 0
        for offset in range(0, sent, 65536):
            yield b" " * min(65536, sent - offset), 0
    Held(addr, 16, script, 0.5, seen, stop).run()


def heads(addr, stop, seen):
    def script():
        yield b"GET /healthz HTTP/1.1\r\nHost: hostile\r\n", 0
        for _ in range(400):
            yield b"X-Padding: " + b"a" * 1010 + b"\r\n", 0
    Held(addr, 1020, script, 1.0, seen, stop).run()


def slow_heads(addr, stop, seen):
    def script():
        for byte in b"GET /healthz HTTP/1.1\r\nHost: hostile\r\n" + b"X" * 10000:
            yield bytes([byte]), 1.0
    Held(addr, 1100, script, 0.1, seen, stop).run()


def tls_handshakes(addr, stop, seen):
    def script():
        yield b"", 3600.0  # connected, and never a byte of the handshake
    Held(addr, 1100, script, 0.1, seen, stop).run()


def non_readers(addr, stop, seen):
    """7 connections, each with the batch sent and its answer never read (a 4 KiB receive
    buffer), each closed and opened again after 12 s (past the server's write timeout)."""
    request, held = post_head("/v1/batch", len(BATCH)) + BATCH, []
    while not stop.is_set():
        while len(held) < 7:
            try:
                sock = connect(addr, receive_buffer=4096)
                sock.sendall(request)
                held.append((time.monotonic(), sock))
                seen["sent"] += 1
            except OSError:
                seen["connect failed"] += 1
                time.sleep(0.1)
        while held and held[0][0] + 12 <= time.monotonic():
            held.pop(0)[1].close()
        time.sleep(0.1)
    for _, sock in held:
        sock.close()


def gzip_fetchers(addr, stop, seen):
    def fetch():
        while not stop.is_set():
            conn = http.client.HTTPConnection(*addr, timeout=60, source_address=(ATTACKER, 0))
            try:
                conn.request("POST", "/v1/batch", BATCH, {"Content-Type": "application/json", "Accept-Encoding": "gzip"})
                response = conn.getresponse()
                size = len(response.read())
                seen[f"{response.status}{' gzip' if response.getheader('content-encoding') == 'gzip' else ''}"] += 1
                if response.status == 200:
                    seen["last size gzipped, MB"] = round(size / 1e6, 1)
                else:
                    time.sleep(0.5)
            except (OSError, http.client.HTTPException) as error:
                seen[f"error {type(error).__name__}"] += 1
            finally:
                conn.close()
    threads = [threading.Thread(target=fetch) for _ in range(2)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()


ATTACKS = {
    "uploads": lambda addr, stop, seen: uploads(addr, stop, seen, 1),
    "uploads-filled": lambda addr, stop, seen: uploads(addr, stop, seen, 4194303),
    "heads": heads,
    "gzip": gzip_fetchers,
    "slow-heads": slow_heads,
    "tls-handshakes": tls_handshakes,
    "non-readers": non_readers,
}


def attacker(name, addr, stop, report):
    """The attack's process: runs until `stop`, then reports what it saw."""
    seen = collections.Counter()
    ATTACKS[name](addr, stop, seen)
    report.put(dict(seen))


def light_client(addr, context, stop, out):
    """POST /v1/impact back to back on one keep-alive connection; reconnect after an error."""
    conn = None
    while not stop.is_set():
        if conn is None:
            conn = (http.client.HTTPSConnection(*addr, timeout=10, context=context) if context
                    else http.client.HTTPConnection(*addr, timeout=10))
        start = time.perf_counter()
        try:
            conn.request("POST", "/v1/impact", LIGHT, {"Content-Type": "application/json"})
            response = conn.getresponse()
            response.read()
            out["statuses"][response.status] += 1
            out["ms"].append((time.perf_counter() - start) * 1000)
            if response.will_close:
                conn.close()
                conn = None
        except (OSError, http.client.HTTPException) as error:
            out["statuses"][f"error {type(error).__name__}"] += 1
            conn.close()
            conn = None
    if conn is not None:
        conn.close()


def probe(addr, context, stop, out):
    """GET /healthz on a new connection every 100 ms, 1 s timeout (the kubelet's default)."""
    while not stop.is_set():
        start = time.perf_counter()
        conn = (http.client.HTTPSConnection(*addr, timeout=1, context=context) if context
                else http.client.HTTPConnection(*addr, timeout=1))
        try:
            conn.request("GET", "/healthz")
            response = conn.getresponse()
            response.read()
            out["statuses"][response.status] += 1
            out["ms"].append((time.perf_counter() - start) * 1000)
        except (OSError, http.client.HTTPException) as error:
            out["statuses"][f"error {type(error).__name__}"] += 1
        finally:
            conn.close()
        time.sleep(max(0.0, 0.1 - (time.perf_counter() - start)))


def certificate(out):
    """A self-signed certificate for 127.0.0.1 (openssl), and a client context trusting it."""
    cert, key = out / "cert.pem", out / "key.pem"
    if not cert.exists():
        subprocess.run(["openssl", "req", "-x509", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1",
                        "-nodes", "-days", "2", "-subj", "/CN=hostile", "-addext", "subjectAltName=IP:127.0.0.1",
                        "-keyout", key, "-out", cert], check=True, capture_output=True)
    return cert, key, ssl.create_default_context(cafile=str(cert))


def run_attack(name, args, out):
    with socket.socket() as free:
        free.bind(("127.0.0.1", 0))
        addr = free.getsockname()
    tls = name == "tls-handshakes"
    extra, context = [], None
    if tls:
        cert, key, context = certificate(out)
        extra = ["--tls-cert", str(cert), "--tls-key", str(key)]
    log = open(out / f"server-{name}.log", "wb")
    server = subprocess.Popen([args.bin, "--bind", f"{addr[0]}:{addr[1]}", "--log-level", "warn", *extra,
                               *args.server_args], stdout=log, stderr=log)
    for _ in range(100):
        try:
            conn = (http.client.HTTPSConnection(*addr, timeout=1, context=context) if context
                    else http.client.HTTPConnection(*addr, timeout=1))
            conn.request("GET", "/healthz")
            if conn.getresponse().status == 200:
                break
        except OSError:
            if server.poll() is not None:
                sys.exit(f"the server exited with {server.returncode}: see {out / f'server-{name}.log'}")
            time.sleep(0.1)
    idle_mb = proc_status(server.pid)[0]

    stop_attack, report = multiprocessing.Event(), multiprocessing.Queue()
    attack = multiprocessing.Process(target=attacker, args=(name, addr, stop_attack, report))
    attack.start()
    time.sleep(args.ramp)
    stop = threading.Event()
    light = {"statuses": collections.Counter(), "ms": []}
    probes = {"statuses": collections.Counter(), "ms": []}
    threads = [threading.Thread(target=light_client, args=(addr, context, stop, light)),
               threading.Thread(target=probe, args=(addr, context, stop, probes))]
    for thread in threads:
        thread.start()
    deadline, peak = time.monotonic() + args.duration, 0.0
    while time.monotonic() < deadline and server.poll() is None:
        peak = max(peak, proc_status(server.pid)[0])
        time.sleep(0.1)
    stop.set()
    for thread in threads:
        thread.join()
    stop_attack.set()
    seen = report.get(timeout=60)
    attack.join(timeout=30)
    if server.poll() is not None:
        return {"name": name, "failed": [f"the server exited with {server.returncode} during the attack"]}
    hwm = proc_status(server.pid)[1]
    server.send_signal(signal.SIGTERM)
    try:
        code = server.wait(timeout=60)
    except subprocess.TimeoutExpired:
        server.kill()
        code = server.wait()
    return {"name": name, "idle_mb": idle_mb, "peak_mb": max(hwm, peak), "light": light, "probes": probes,
            "seen": seen, "exit": code}


def summary(result, args):
    name = result["name"]
    if "failed" in result:
        print(f"{name}: FAILED: {result['failed'][0]}")
        return result["failed"]
    failures = []
    lines = [f"== {name}"]
    for who, out in (("light impacts", result["light"]), ("probes /healthz", result["probes"])):
        ms = sorted(out["ms"])
        n = sum(out["statuses"].values())
        lines.append(f"{who}: {n} ({n / args.duration:.0f}/s), statuses {statuses(out['statuses'])}; ms p50 "
                     f"{percentile(ms, 50):.1f}, p99 {percentile(ms, 99):.1f}, max {percentile(ms, 100):.1f}")
        if n == 0 or any(status != 200 for status in out["statuses"]):
            failures.append(f"{name}: {who} not all 200")
    ms = sorted(result["light"]["ms"])
    if ms and percentile(ms, 99) >= args.p99_target_ms:
        failures.append(f"{name}: light p99 {percentile(ms, 99):.1f} ms >= {args.p99_target_ms} ms")
    lines.append(f"attackers saw: {', '.join(f'{k}: {v}' for k, v in sorted(result['seen'].items())) or 'nothing'}")
    lines.append(f"server RSS: idle {result['idle_mb']:.1f} MB, peak {result['peak_mb']:.1f} MB; "
                 f"exit code after SIGTERM {result['exit']}")
    if result["peak_mb"] >= args.rss_target_mb:
        failures.append(f"{name}: peak RSS {result['peak_mb']:.1f} MB >= {args.rss_target_mb} MB")
    if result["exit"] != 0:
        failures.append(f"{name}: exit code {result['exit']}")
    print("\n".join(lines), flush=True)
    return failures


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--bin", type=Path, default=ROOT / "target/release/airdrop-planner")
    parser.add_argument("--duration", type=float, default=8, help="seconds of measurement per attack (default 8)")
    parser.add_argument("--ramp", type=float, default=1.5, help="seconds of attack before measuring (default 1.5)")
    parser.add_argument("--attack", action="append", choices=list(ATTACKS), help="attack to run (default: all)")
    parser.add_argument("--p99-target-ms", type=float, default=50)
    parser.add_argument("--rss-target-mb", type=float, default=200)
    parser.add_argument("server_args", nargs="*", help="arguments for the server, after --")
    args = parser.parse_args()
    if not args.bin.exists():
        sys.exit(f"{args.bin} is missing: run cargo build --release")
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    resource.setrlimit(resource.RLIMIT_NOFILE, (min(hard, 8192), hard))
    out = ROOT / "target/bench-hostile"
    out.mkdir(parents=True, exist_ok=True)
    print(f"hostile: {args.bin} {' '.join(args.server_args) or '(defaults)'}; attackers on {ATTACKER}, light client "
          f"and probe on 127.0.0.1; {args.ramp:g} s of attack, then {args.duration:g} s measured; "
          f"{os.cpu_count()} cores", flush=True)
    failures = []
    for name in args.attack or list(ATTACKS):
        failures += summary(run_attack(name, args, out), args)
    if failures:
        print("FAILED: " + "; ".join(failures))
        return 1
    print("hostile: every target met")
    return 0


if __name__ == "__main__":
    sys.exit(main())
