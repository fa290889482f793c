#!/usr/bin/python3
"""Hostile-client suite of the annulus gRPC service (Debian's python3-grpcio, loopback only).

Starts `annulus serve` (secure defaults: the token it creates in its data directory) on the test
fixture model (tests/fixtures/analytic-model.json, not the shipped model) and, bounded in count
and time:
  - raw-bytes fuzz: seeded random bodies to every method, unary and streaming; counts per status;
  - amplification: one Recommend with 100,000 bad setpoints; the answer stays a few KiB;
  - FIFO: two reloads of a named pipe in the models directory, answered at once, Predict unharmed;
  - half-open HTTP: six half-sent requests; /metrics still answers;
  - soak: Predict from four threads for SOAK_S seconds; RSS growth under 5 %;
  - SIGTERM with open telemetry streams, open watches and reloads in flight: exit 0 within 5 s.
Messages are encoded by hand (a few protobuf wire helpers), so no stubs are generated.
Prints the figures; exit 0 when every check passes.

usage: service_hostile_test.py --cli PATH/annulus --source REPO_ROOT
"""
import argparse
import json
import os
import random
import shutil
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request

import grpc

FUZZ_PER_METHOD = 200
SOAK_S = 12.0
FAILURES = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what, flush=True)
    if not cond:
        FAILURES.append(what)


# ---- protobuf wire format ----
def varint(n):
    out = bytearray()
    while True:
        b = n & 0x7F
        n >>= 7
        if n:
            out.append(b | 0x80)
        else:
            out.append(b)
            return bytes(out)


def field_bytes(num, data):
    return varint(num << 3 | 2) + varint(len(data)) + data


def field_double(num, value):
    return varint(num << 3 | 1) + struct.pack("<d", value)


def point(rpm):
    return field_double(1, rpm)  # OperatingPoint.rotary_speed_rpm


ADV = "/annulus.v1.AdvisoryService/"
REC = "/annulus.v1.RecomputationService/"
UNARY = [ADV + m for m in ("Predict", "Recommend", "EstimateFriction", "ListModels", "GetModel",
                           "ReloadModel", "TorqueDrag")] + \
        [REC + m for m in ("SubmitRecomputation", "GetRecomputation", "ListRecomputations",
                           "CancelRecomputation")]


def rss_kib(pid):
    with open("/proc/%d/status" % pid) as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    return -1


def start_server(cli, work, model):
    ready = os.path.join(work, "ready.json")
    log = open(os.path.join(work, "serve.log"), "w")
    proc = subprocess.Popen([cli, "serve", "--model", model, "--listen", "127.0.0.1:0",
                             "--metrics", "127.0.0.1:0", "--data-dir", os.path.join(work, "var"),
                             "--ready-file", ready], stderr=log)
    deadline = time.time() + 20
    while time.time() < deadline and not os.path.exists(ready):
        if proc.poll() is not None:
            raise SystemExit("annulus serve exited early; see " + log.name)
        time.sleep(0.05)
    time.sleep(0.1)
    with open(ready) as f:
        return proc, json.load(f)


def raw_unary(channel, method):
    return channel.unary_unary(method, request_serializer=None, response_deserializer=None)


def code_of(call, *args, **kw):
    try:
        call(*args, **kw)
        return grpc.StatusCode.OK, None
    except grpc.RpcError as e:
        return e.code(), e


def fuzz(channel, md):
    rng = random.Random(20261218)
    counts = {}
    for method in UNARY:
        call = raw_unary(channel, method)
        for _ in range(FUZZ_PER_METHOD):
            body = bytes(rng.getrandbits(8) for _ in range(rng.randint(1, 64)))
            code, _ = code_of(call, body, timeout=5, metadata=md)
            counts[code.name] = counts.get(code.name, 0) + 1
    watch = channel.unary_stream(REC + "WatchRecomputation", request_serializer=None,
                                 response_deserializer=None)
    for _ in range(FUZZ_PER_METHOD):
        body = bytes(rng.getrandbits(8) for _ in range(rng.randint(1, 64)))
        try:
            for _m in watch(body, timeout=5, metadata=md):
                pass
            code = grpc.StatusCode.OK
        except grpc.RpcError as e:
            code = e.code()
        counts[code.name] = counts.get(code.name, 0) + 1
    stream = channel.stream_stream(ADV + "StreamAdvisories", request_serializer=None,
                                   response_deserializer=None)
    for _ in range(FUZZ_PER_METHOD // 4):
        frames = [bytes(rng.getrandbits(8) for _ in range(rng.randint(1, 64)))
                  for _ in range(rng.randint(1, 8))]
        try:
            for _m in stream(iter(frames), timeout=5, metadata=md):
                pass
            code = grpc.StatusCode.OK
        except grpc.RpcError as e:
            code = e.code()
        counts[code.name] = counts.get(code.name, 0) + 1
    return counts


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", required=True)
    ap.add_argument("--source", required=True)
    # An AddressSanitizer build: its allocator keeps freed blocks in quarantine (256 MB by
    # default), so RSS grows with the allocation rate and says nothing of a leak there.
    ap.add_argument("--sanitized", action="store_true")
    args = ap.parse_args()
    work = tempfile.mkdtemp(prefix="annulus-hostile-")
    models = os.path.join(work, "models")
    os.makedirs(models)
    model = os.path.join(models, "model.json")
    shutil.copy(os.path.join(args.source, "tests", "fixtures", "analytic-model.json"), model)
    proc, ports = start_server(args.cli, work, model)
    target = "127.0.0.1:%d" % ports["grpc_port"]
    channel = grpc.insecure_channel(target)
    predict = raw_unary(channel, ADV + "Predict")
    good = field_bytes(1, point(600))
    try:
        token_path = os.path.join(work, "var", "token")
        check(os.path.exists(token_path) and (os.stat(token_path).st_mode & 0o777) == 0o600,
              "first start wrote the token file with mode 0600")
        token = open(token_path).read().strip() if os.path.exists(token_path) else "none"
        md = (("authorization", "Bearer " + token),)
        check(code_of(predict, good, timeout=5)[0] == grpc.StatusCode.OK, "Predict answers")
        code, _ = code_of(raw_unary(channel, ADV + "ReloadModel"), b"", timeout=5)
        check(code == grpc.StatusCode.UNAUTHENTICATED, "ReloadModel without the token: %s" % code.name)

        # Raw-bytes fuzz over every method.
        t0 = time.time()
        counts = fuzz(channel, md)
        total = sum(counts.values())
        print("fuzz: %d calls in %.1f s, by status: %s" % (total, time.time() - t0,
              json.dumps(dict(sorted(counts.items())))), flush=True)
        check("UNIMPLEMENTED" not in counts and "UNKNOWN" not in counts and "INTERNAL" not in counts,
              "fuzz: no UNIMPLEMENTED, UNKNOWN or INTERNAL")
        check(proc.poll() is None and code_of(predict, good, timeout=5)[0] == grpc.StatusCode.OK,
              "server alive and answering after the fuzz")

        # Amplification: 100,000 bad setpoints in one Recommend (~500 kB).
        before = rss_kib(proc.pid)
        body = field_bytes(1, point(600)) + field_bytes(2, field_bytes(1, b"x")) * 100000
        code, err = code_of(raw_unary(channel, ADV + "Recommend"), body, timeout=10)
        trailer = sum(len(k) + len(v) for k, v in (err.trailing_metadata() or ())) if err else 0
        after = rss_kib(proc.pid)
        print("amplification: %d-byte request -> %s, %d bytes of trailers, RSS %d -> %d KiB"
              % (len(body), code.name, trailer, before, after), flush=True)
        check(code == grpc.StatusCode.INVALID_ARGUMENT, "amplification answered INVALID_ARGUMENT")
        check(trailer < 8192, "amplification trailers under 8 KiB")
        check(after - before < 30 * 1024, "amplification RSS growth under 30 MB")

        # FIFO in the models directory: two reloads, answered at once; Predict unharmed.
        fifo = os.path.join(models, "pipe.json")
        os.mkfifo(fifo)
        results = []
        t0 = time.time()

        def reload_fifo():
            results.append(code_of(raw_unary(channel, ADV + "ReloadModel"),
                                   field_bytes(1, fifo.encode()), timeout=10, metadata=md))
        threads = [threading.Thread(target=reload_fifo) for _ in range(2)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        fifo_s = time.time() - t0
        check(all(c == grpc.StatusCode.INVALID_ARGUMENT and "not a regular file" in e.details()
                  for c, e in results), "FIFO reloads refused as 'not a regular file'")
        check(fifo_s < 2.0, "FIFO reloads answered in %.2f s" % fifo_s)
        check(code_of(predict, good, timeout=2)[0] == grpc.StatusCode.OK, "Predict during FIFO")

        # Half-open HTTP requests.
        held = []
        for _ in range(6):
            s = socket.create_connection(("127.0.0.1", ports["metrics_port"]), timeout=5)
            s.sendall(b"GET / HTTP/1.1\r\n")
            held.append(s)
        t0 = time.time()
        try:
            with urllib.request.urlopen("http://127.0.0.1:%d/metrics" % ports["metrics_port"],
                                        timeout=5) as r:
                text = r.read().decode()
        except OSError:
            text = ""
        http_s = time.time() - t0
        check("grpc_server_handled_total" in text and http_s < 1.0,
              "/metrics answers with six half-open requests held (%.3f s)" % http_s)
        for s in held:
            s.close()
        check('grpc_code="InvalidArgument",grpc_method="Predict"' in text or
              ('grpc_method="Predict"' in text and "InvalidArgument" in text),
              "fuzzed calls are counted in grpc_server_handled_total")

        # Soak: Predict from four threads; RSS after a warm-up against RSS at the end.
        stop = time.time() + SOAK_S
        done = [0, 0]
        lock = threading.Lock()

        def soak():
            ch = grpc.insecure_channel(target)
            call = raw_unary(ch, ADV + "Predict")
            ok = bad = 0
            while time.time() < stop:
                try:
                    call(good, timeout=5)
                    ok += 1
                except grpc.RpcError:
                    bad += 1
            with lock:
                done[0] += ok
                done[1] += bad
            ch.close()
        workers = [threading.Thread(target=soak) for _ in range(4)]
        for w in workers:
            w.start()
        time.sleep(2.0)
        rss_start = rss_kib(proc.pid)
        for w in workers:
            w.join()
        rss_end = rss_kib(proc.pid)
        growth = (rss_end - rss_start) / rss_start
        print("soak: %d calls OK, %d failed in %.0f s; RSS %d -> %d KiB (%+.2f %%)"
              % (done[0], done[1], SOAK_S, rss_start, rss_end, 100 * growth), flush=True)
        check(done[1] == 0 and done[0] > 1000, "soak calls all OK")
        if args.sanitized:
            print("soak RSS growth not checked: sanitized build (ASan quarantine)", flush=True)
        else:
            check(growth < 0.05, "soak RSS growth under 5 %")

        # SIGTERM with open streams, watches and reloads in flight.
        sub = field_bytes(1, field_bytes(3, point(450)) + field_bytes(12, b"calibration") +
                          field_bytes(14, b"added-mass"))
        rec = raw_unary(channel, REC + "SubmitRecomputation")(sub, timeout=10, metadata=md)
        name = rec[2:2 + rec[1]] if rec[:1] == b"\x0a" else b""
        check(name.startswith(b"recomputations/"), "a recomputation to watch: %r" % name)
        streams_done = threading.Event()

        def idle_requests():  # a stream that stays open, sending nothing
            streams_done.wait(30)
            return
            yield
        streams = [channel.stream_stream(ADV + "StreamAdvisories", request_serializer=None,
                                         response_deserializer=None)(idle_requests(), timeout=30,
                                                                     metadata=md)
                   for _ in range(3)]
        watches = [channel.unary_stream(REC + "WatchRecomputation", request_serializer=None,
                                        response_deserializer=None)(field_bytes(1, name), timeout=30,
                                                                    metadata=md) for _ in range(3)]
        for w in watches:
            next(w)  # the first state: the watch is open
        reload_codes = []

        def reload_model():
            reload_codes.append(code_of(raw_unary(channel, ADV + "ReloadModel"),
                                        field_bytes(1, model.encode()), timeout=10, metadata=md)[0])
        reloads = [threading.Thread(target=reload_model) for _ in range(6)]
        for r in reloads:
            r.start()
        t0 = time.time()
        proc.send_signal(signal.SIGTERM)
        try:
            rc = proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            rc = proc.wait()
        shutdown_s = time.time() - t0
        for r in reloads:
            r.join()
        print("SIGTERM with 3 streams, 3 watches and 6 reloads in flight: exit %d after %.2f s; "
              "reloads %s" % (rc, shutdown_s, sorted(c.name for c in reload_codes)), flush=True)
        check(rc == 0 and shutdown_s <= 5.0, "SIGTERM exits 0 within 5 s")
        streams_done.set()
        for s in streams:
            s.cancel()
        for w in watches:
            w.cancel()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        channel.close()
    if FAILURES:
        print("%d check(s) failed; server log in %s" % (len(FAILURES), work))
        return 1
    shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
