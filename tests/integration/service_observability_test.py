#!/usr/bin/python3
"""Observability of a running annulus server, end to end with the real tools:

1. `promtool check rules` / `check config` on deploy/prometheus/ (Debian package prometheus);
2. a real Prometheus server scrapes a running `annulus serve` (test-fixture model) under traffic,
   and every panel query of deploy/grafana/dashboards/annulus.json returns data;
3. the built-in dashboard page, rendered by headless Chromium (Debian chromium): a screenshot
   whose four charts show their data lines (pixels of each series colour in each chart).

usage: service_observability_test.py --cli PATH/annulus --source REPO_ROOT [--keep DIR]
"""
import argparse
import json
import os
import shutil
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time
import urllib.parse
import urllib.request
import zlib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import service_client_test as common  # noqa: E402  (stub generation, server start, check)

check = common.check


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def http_get(url, timeout=5):
    with urllib.request.urlopen(url, timeout=timeout) as r:
        return r.read()


def traffic(stubs, stop):
    """Good, bad, out-of-envelope and streamed requests until `stop` is set."""
    import grpc
    pb, stub = stubs
    i = 0
    while not stop.is_set():
        rpm = 150 + (i * 37) % 600
        try:
            stub.Predict(pb.PredictRequest(point=pb.OperatingPoint(
                rotary_speed_rpm=rpm, feed_force_N=8000, flow_rate_L_min=50)), timeout=2)
            if i % 4 == 0:  # outside the fixture's envelope (100..800 rpm)
                stub.Predict(pb.PredictRequest(point=pb.OperatingPoint(rotary_speed_rpm=1500)), timeout=2)
            if i % 5 == 0:
                stub.Predict(pb.PredictRequest(point=pb.OperatingPoint(rotary_speed_rpm=-1)), timeout=2)
        except grpc.RpcError:
            pass
        if i % 10 == 0:
            frames = [pb.StreamAdvisoriesRequest(frame=pb.TelemetryFrame(
                time_unix_ms=1_700_000_000_000 + 1000 * k,
                channels=[pb.TelemetryChannel(mnemonic="RPMA", value=400 + k, unit="rpm"),
                          pb.TelemetryChannel(mnemonic="WOBA", value=10, unit="kN")]))
                for k in range(3)]
            try:
                list(stub.StreamAdvisories(iter(frames), timeout=5))
            except grpc.RpcError:
                pass
        i += 1
        time.sleep(0.01)


def read_png(path):
    """RGB(A) 8-bit PNG -> (width, height, channels, rows of bytes)."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, width = 8, b"", 0
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, color = struct.unpack(">IIBB", body[:10])
            assert depth == 8 and color in (2, 6), "unsupported PNG %d/%d" % (depth, color)
            channels = 3 if color == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw = zlib.decompress(idat)
    stride = width * channels
    rows, prev = [], bytearray(stride)
    for y in range(height):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for x in range(stride):
            a = line[x - channels] if x >= channels else 0
            b = prev[x]
            c = prev[x - channels] if x >= channels else 0
            if f == 1:
                line[x] = (line[x] + a) & 0xFF
            elif f == 2:
                line[x] = (line[x] + b) & 0xFF
            elif f == 3:
                line[x] = (line[x] + (a + b) // 2) & 0xFF
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 0xFF
        rows.append(bytes(line))
        prev = line
    return width, height, channels, rows


def count_colour(png, hex_colour, box, tol=40):
    """Pixels within `tol` per channel of the colour (lines are antialiased, 3 px wide)."""
    width, height, ch, rows = png
    r0, g0, b0 = (int(hex_colour[i:i + 2], 16) for i in (1, 3, 5))
    x0, y0, x1, y1 = box
    n = 0
    for y in range(max(0, y0), min(height, y1)):
        row = rows[y]
        for x in range(max(0, x0), min(width, x1)):
            i = x * ch
            if abs(row[i] - r0) <= tol and abs(row[i + 1] - g0) <= tol and abs(row[i + 2] - b0) <= tol:
                n += 1
    return n


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", required=True)
    ap.add_argument("--source", required=True)
    ap.add_argument("--keep", help="copy the screenshot here")
    args = ap.parse_args()
    deploy = os.path.join(args.source, "deploy")
    for tool in ("promtool", "prometheus"):
        if not shutil.which(tool):
            print("FAIL %s not found: install the Debian package prometheus (deploy/install-deps.sh)" % tool)
            return 1
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if not chromium:
        print("FAIL chromium not found: install the Debian package chromium (deploy/install-deps.sh)")
        return 1

    rc = subprocess.call(["promtool", "check", "rules", os.path.join(deploy, "prometheus", "alerts.yml")])
    check(rc == 0, "promtool check rules deploy/prometheus/alerts.yml")
    rc = subprocess.call(["promtool", "check", "config", os.path.join(deploy, "prometheus", "prometheus.yml")])
    check(rc == 0, "promtool check config deploy/prometheus/prometheus.yml")

    work = tempfile.mkdtemp(prefix="annulus-obs-")
    common.generate_stubs(args.source, work)
    import importlib
    import grpc
    pb = importlib.import_module("annulus.v1.advisory_pb2")
    pbg = importlib.import_module("annulus.v1.advisory_pb2_grpc")
    server, ports = common.start_server(args.cli, args.source, work)
    prom = None
    stop = threading.Event()
    try:
        channel = grpc.insecure_channel("127.0.0.1:%d" % ports["grpc_port"])
        stub = pbg.AdvisoryServiceStub(channel)
        load = threading.Thread(target=traffic, args=((pb, stub), stop), daemon=True)
        load.start()

        # A real Prometheus on the shipped config, pointed at this server, scraping every second.
        cfg_text = open(os.path.join(deploy, "prometheus", "prometheus.yml")).read()
        cfg_text = cfg_text.replace("127.0.0.1:9464", "127.0.0.1:%d" % ports["metrics_port"])
        cfg_text = cfg_text.replace("scrape_interval: 15s", "scrape_interval: 1s")
        cfg_text = cfg_text.replace("evaluation_interval: 15s", "evaluation_interval: 1s")
        cfg = os.path.join(work, "prometheus.yml")
        open(cfg, "w").write(cfg_text)
        shutil.copy(os.path.join(deploy, "prometheus", "alerts.yml"), os.path.join(work, "alerts.yml"))
        prom_port = free_port()
        prom = subprocess.Popen(["prometheus", "--config.file=" + cfg,
                                 "--storage.tsdb.path=" + os.path.join(work, "tsdb"),
                                 "--web.listen-address=127.0.0.1:%d" % prom_port],
                                stdout=subprocess.DEVNULL, stderr=open(os.path.join(work, "prometheus.log"), "w"))
        base = "http://127.0.0.1:%d" % prom_port

        def query(expr):
            url = base + "/api/v1/query?" + urllib.parse.urlencode({"query": expr})
            return json.loads(http_get(url))

        deadline = time.time() + 30
        while time.time() < deadline:
            try:
                r = query('up{job="annulus"}')
                if r["data"]["result"] and r["data"]["result"][0]["value"][1] == "1":
                    break
            except Exception:
                pass
            time.sleep(0.5)
        time.sleep(8)  # several scrapes of traffic, so rates over 5 s windows have points

        dash = json.load(open(os.path.join(deploy, "grafana", "dashboards", "annulus.json")))
        check(dash.get("uid") == "annulus-service", "dashboard has the stable uid annulus-service")
        check(any(v.get("type") == "datasource" and v.get("name") == "datasource"
                  for v in dash["templating"]["list"]), "dashboard has a datasource variable")
        n_queries = 0
        for panel in dash["panels"]:
            check(panel["datasource"]["uid"] == "${datasource}", "panel '%s' uses $datasource" % panel["title"])
            for t in panel["targets"]:
                expr = t["expr"].replace("$__rate_interval", "5s")
                r = query(expr)
                n_queries += 1
                ok = r.get("status") == "success" and len(r["data"]["result"]) > 0
                check(ok, "panel '%s' %s: %s" % (panel["title"], t["refId"],
                                                  "%d series" % len(r["data"]["result"]) if ok else r))
        check(n_queries >= 10, "%d panel queries run against Prometheus" % n_queries)
        rules = json.loads(http_get(base + "/api/v1/rules"))
        groups = rules["data"]["groups"]
        check(len(groups) == 1 and all(rule["health"] == "ok" for rule in groups[0]["rules"]),
              "Prometheus evaluates the alert rules without errors")

        # The built-in dashboard in headless Chromium.
        shot = os.path.join(work, "dashboard.png")
        url = "http://127.0.0.1:%d/" % ports["metrics_port"]
        chrome = [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                  "--hide-scrollbars", "--user-data-dir=" + os.path.join(work, "chrome"),
                  "--window-size=1200,760", "--virtual-time-budget=4000"]
        subprocess.run(chrome + ["--screenshot=" + shot, url], stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL, timeout=90)
        dom = subprocess.run(chrome + ["--dump-dom", url], capture_output=True, text=True, timeout=90).stdout
        check(os.path.exists(shot), "chromium wrote a screenshot")
        if args.keep and os.path.exists(shot):
            shutil.copy(shot, args.keep)
        check('data-rendered="0"' not in dom and "data-rendered=" in dom,
              "dashboard drew its charts from data (%s)" % (dom[dom.find("data-rendered"):][:20]))
        if os.path.exists(shot):
            png = read_png(shot)
            w, h = png[0], png[1]
            # The 2 x 2 chart grid below the tiles (1200 x 760 window): columns split at
            # x = 582, rows at y = 381 (the gap between the chart frames).
            mid_x, mid_y = 582, 381
            boxes = {"request rate": (0, 0, mid_x, mid_y), "latency": (mid_x, 0, w, mid_y),
                     "risk": (0, mid_y, mid_x, h), "out of envelope": (mid_x, mid_y, w, h)}
            series = [("request rate", "#1f77b4", "all RPCs"), ("request rate", "#d62728", "errors"),
                      ("latency", "#2ca02c", "p50"), ("latency", "#ff7f0e", "p99"),
                      ("out of envelope", "#9467bd", "out of envelope")]
            for chart, colour, name in series:
                n = count_colour(png, colour, boxes[chart])
                check(n > 150, "screenshot: %s chart shows its %s line (%d px of %s)" % (chart, name, n, colour))
            risk_px = sum(count_colour(png, c, boxes["risk"]) for c in ("#17becf", "#bcbd22", "#e377c2"))
            check(risk_px > 150, "screenshot: risk chart shows risk-level lines (%d px)" % risk_px)
    finally:
        stop.set()
        if prom:
            prom.terminate()
            try:
                prom.wait(timeout=10)
            except subprocess.TimeoutExpired:
                prom.kill()
        server.send_signal(signal.SIGTERM)
        try:
            server.wait(timeout=15)
        except subprocess.TimeoutExpired:
            server.kill()
    if common.FAILURES:
        print("%d check(s) failed" % len(common.FAILURES))
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
