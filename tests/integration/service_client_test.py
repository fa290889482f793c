#!/usr/bin/python3
"""Second client of the annulus gRPC service, in Python (Debian's python3-grpcio).

Starts `annulus serve` on the test-fixture model (tests/fixtures/analytic-model.json, calibrated on
an analytic case; not the shipped model) on free loopback ports, then calls Predict, a bad request
(INVALID_ARGUMENT with google.rpc.BadRequest naming the fields), grpc.health.v1 and server
reflection, and stops the server with SIGTERM. Stubs are generated at test time with grpc_tools
(python3-grpc-tools) from proto/. Exit 0 when every check passes.

usage: service_client_test.py --cli PATH/annulus --source REPO_ROOT
"""
import argparse
import importlib
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import grpc

# grpc.reflection.v1alpha, the messages this test needs (same names and field numbers as
# grpc/grpc-proto's reflection.proto); the server speaks the full protocol.
REFLECTION_PROTO = """
syntax = "proto3";
package grpc.reflection.v1alpha;
message ServerReflectionRequest {
  string host = 1;
  oneof message_request {
    string file_by_filename = 3;
    string file_containing_symbol = 4;
    string list_services = 7;
  }
}
message FileDescriptorResponse { repeated bytes file_descriptor_proto = 1; }
message ServiceResponse { string name = 1; }
message ListServiceResponse { repeated ServiceResponse service = 1; }
message ErrorResponse { int32 error_code = 1; string error_message = 2; }
message ServerReflectionResponse {
  string valid_host = 1;
  ServerReflectionRequest original_request = 2;
  oneof message_response {
    FileDescriptorResponse file_descriptor_response = 4;
    ListServiceResponse list_services_response = 6;
    ErrorResponse error_response = 7;
  }
}
service ServerReflection {
  rpc ServerReflectionInfo(stream ServerReflectionRequest) returns (stream ServerReflectionResponse);
}
"""

FAILURES = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what, flush=True)
    if not cond:
        FAILURES.append(what)


def generate_stubs(source, out_dir):
    """Python stubs from proto/. The system protoc (protobuf-compiler, same release as
    python3-protobuf) with grpc_python_plugin (protobuf-compiler-grpc) understands proto3
    `optional`; Debian's grpc_tools bundles an older protoc that does not, so it is the fallback."""
    refl_dir = os.path.join(out_dir, "reflsrc")
    os.makedirs(os.path.join(refl_dir, "grpc_reflection_test"), exist_ok=True)
    with open(os.path.join(refl_dir, "grpc_reflection_test", "reflection.proto"), "w") as f:
        f.write(REFLECTION_PROTO)
    # google/ and grpc/ would shadow the installed google.protobuf and grpc packages: the
    # standard protos are compiled from copies under test-only module names (package and
    # message names, hence wire names and type URLs, stay the same).
    for src, dst in (("google/rpc/status.proto", "annulus_test_rpc/status.proto"),
                     ("google/rpc/error_details.proto", "annulus_test_rpc/error_details.proto"),
                     ("grpc/health/v1/health.proto", "annulus_test_health/health.proto")):
        os.makedirs(os.path.join(refl_dir, os.path.dirname(dst)), exist_ok=True)
        shutil.copy(os.path.join(source, "proto", src), os.path.join(refl_dir, dst))
    files = [
        "annulus/v1/advisory.proto",
        "annulus_test_rpc/status.proto",
        "annulus_test_rpc/error_details.proto",
        "annulus_test_health/health.proto",
        "grpc_reflection_test/reflection.proto",
    ]
    include = ["-I" + os.path.join(source, "proto"), "-I" + refl_dir, "-I/usr/include"]
    outs = ["--python_out=" + out_dir, "--grpc_python_out=" + out_dir]
    plugin = shutil.which("grpc_python_plugin")
    if shutil.which("protoc") and plugin:
        cmd = ["protoc", "--plugin=protoc-gen-grpc_python=" + plugin] + include + outs + files
        rc = subprocess.call(cmd)
    else:
        from grpc_tools import protoc
        rc = protoc.main(["grpc_tools.protoc"] + include + outs + files)
    if rc != 0:
        raise SystemExit("protoc failed with %d" % rc)
    for pkg in ["annulus", "annulus/v1", "annulus_test_rpc", "annulus_test_health",
                "grpc_reflection_test"]:
        open(os.path.join(out_dir, pkg, "__init__.py"), "a").close()
    sys.path.insert(0, out_dir)


def start_server(cli, source, work):
    ready = os.path.join(work, "ready.json")
    model = os.path.join(source, "tests", "fixtures", "analytic-model.json")
    proc = subprocess.Popen([cli, "serve", "--model", model, "--listen", "127.0.0.1:0",
                             "--metrics", "127.0.0.1:0", "--data-dir", os.path.join(work, "var"),
                             "--ready-file", ready], stderr=subprocess.PIPE)
    deadline = time.time() + 20
    while time.time() < deadline and not os.path.exists(ready):
        if proc.poll() is not None:
            raise SystemExit("annulus serve exited early: " + proc.stderr.read().decode())
        time.sleep(0.05)
    time.sleep(0.05)
    with open(ready) as f:
        return proc, json.load(f)


def stream_rig_frames(stub, pb):
    """StreamAdvisories with what rig feeds carry (seeded): 10 % empty samples, -999.25 nulls,
    negative rpm, a density channel reading 5.56 g/cm3, WOB in t. Every frame is answered and
    every rejected value listed with its reason; the stream ends OK."""
    import random
    rng = random.Random(7)
    injected = {"null": 0, "implausible": 0}
    frames = []
    for k in range(500):
        chans = []
        for mnemonic, value, unit in (("RPMA", 300.0, "rpm"), ("WOBA", 4.0, "t"),
                                      ("MFIA", 50.0, "L/min"), ("TQA", 0.012, "kN.m"),
                                      ("MDIA", 5.56 if 200 <= k < 220 else 1.2, "g/cm3")):
            r = rng.random()
            if r < 0.10:
                chans.append(pb.TelemetryChannel(mnemonic=mnemonic, unit=unit, empty=True))
                injected["null"] += 1
            elif r < 0.12:
                chans.append(pb.TelemetryChannel(mnemonic=mnemonic, value=-999.25, unit=unit))
                injected["null"] += 1
            else:
                if mnemonic == "RPMA" and r > 0.99:
                    value = -value
                if value < 0 or value == 5.56:
                    injected["implausible"] += 1
                chans.append(pb.TelemetryChannel(mnemonic=mnemonic, value=value, unit=unit))
        frames.append(pb.StreamAdvisoriesRequest(frame=pb.TelemetryFrame(
            time_unix_ms=1_700_000_000_000 + 1000 * k, channels=chans)))
    requests = [pb.StreamAdvisoriesRequest(config=pb.StreamConfig(
        base_point=pb.OperatingPoint(rotary_speed_rpm=300)))] + frames
    got = list(stub.StreamAdvisories(iter(requests), timeout=30))
    check(len(got) == 500, "StreamAdvisories answers every frame (%d of 500)" % len(got))
    reasons = {}
    for a in got:
        for i in a.channel_issues:
            reasons[i.reason] = reasons.get(i.reason, 0) + 1
    check(reasons == injected, "every rejected value listed with its reason: %s (injected %s)"
          % (reasons, injected))
    check(all(a.rig_state for a in got) and all(a.HasField("prediction") for a in got),
          "every advisory has a rig state and a prediction")
    wob = [a.point.feed_force_N for a in got if abs(a.point.feed_force_N - 4000 * 9.80665) < 1e-6]
    check(len(wob) > 400, "WOB in t read as weight (%d frames at 39.2 kN)" % len(wob))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", required=True)
    ap.add_argument("--source", required=True)
    args = ap.parse_args()
    work = tempfile.mkdtemp(prefix="annulus-pyclient-")
    generate_stubs(args.source, work)
    advisory_pb2 = importlib.import_module("annulus.v1.advisory_pb2")
    advisory_grpc = importlib.import_module("annulus.v1.advisory_pb2_grpc")
    status_pb2 = importlib.import_module("annulus_test_rpc.status_pb2")
    details_pb2 = importlib.import_module("annulus_test_rpc.error_details_pb2")
    health_pb2 = importlib.import_module("annulus_test_health.health_pb2")
    health_grpc = importlib.import_module("annulus_test_health.health_pb2_grpc")
    refl_pb2 = importlib.import_module("grpc_reflection_test.reflection_pb2")
    refl_grpc = importlib.import_module("grpc_reflection_test.reflection_pb2_grpc")

    proc, ports = start_server(args.cli, args.source, work)
    try:
        channel = grpc.insecure_channel("127.0.0.1:%d" % ports["grpc_port"])
        stub = advisory_grpc.AdvisoryServiceStub(channel)

        # Predict: the README's client snippet, more or less.
        req = advisory_pb2.PredictRequest(point=advisory_pb2.OperatingPoint(
            rotary_speed_rpm=600, feed_force_N=10000, flow_rate_L_min=50,
            kinematic_viscosity_m2_s=1e-6, density_kg_m3=1000))
        resp = stub.Predict(req, timeout=5)
        p = resp.prediction
        check(math.isfinite(p.friction_torque_Nm.mean) and p.friction_torque_Nm.std > 0,
              "Predict: friction torque %.4g +- %.3g N m" % (p.friction_torque_Nm.mean,
                                                            p.friction_torque_Nm.std))
        check(len(p.modes) > 0 and p.modes[0].frequency_Hz > 0,
              "Predict: %d natural modes, first %.4g Hz" % (len(p.modes), p.modes[0].frequency_Hz if p.modes else 0))
        check(p.model_name != "" and p.in_envelope, "Predict: model %s %s, in envelope" % (p.model_name, p.model_version))

        # A bad request: every bad field named in google.rpc.BadRequest.
        bad = advisory_pb2.PredictRequest(point=advisory_pb2.OperatingPoint(
            rotary_speed_rpm=float("nan"), density_kg_m3=-3.0))
        try:
            stub.Predict(bad, timeout=5)
            check(False, "bad request refused")
        except grpc.RpcError as e:
            check(e.code() == grpc.StatusCode.INVALID_ARGUMENT, "bad request: %s" % e.code())
            fields = []
            for key, value in e.trailing_metadata() or ():
                if key == "grpc-status-details-bin":
                    st = status_pb2.Status.FromString(value)
                    for any_msg in st.details:
                        br = details_pb2.BadRequest()
                        if any_msg.Unpack(br):
                            fields += [v.field for v in br.field_violations]
            check(sorted(fields) == ["point.density_kg_m3", "point.rotary_speed_rpm"],
                  "bad request names its fields: %s" % fields)

        # Health.
        health = health_grpc.HealthStub(channel)
        for service in ("", "annulus.v1.AdvisoryService"):
            hs = health.Check(health_pb2.HealthCheckRequest(service=service), timeout=5)
            check(hs.status == health_pb2.HealthCheckResponse.SERVING, "health '%s' SERVING" % service)

        # Reflection: list the services, then fetch the descriptor of ours.
        refl = refl_grpc.ServerReflectionStub(channel)
        reqs = [refl_pb2.ServerReflectionRequest(list_services=""),
                refl_pb2.ServerReflectionRequest(file_containing_symbol="annulus.v1.AdvisoryService")]
        answers = list(refl.ServerReflectionInfo(iter(reqs), timeout=5))
        names = [s.name for s in answers[0].list_services_response.service]
        check("annulus.v1.AdvisoryService" in names and "grpc.health.v1.Health" in names,
              "reflection lists %s" % names)
        from google.protobuf import descriptor_pb2
        files = [descriptor_pb2.FileDescriptorProto.FromString(b)
                 for b in answers[1].file_descriptor_response.file_descriptor_proto]
        check(any(f.name == "annulus/v1/advisory.proto" and
                  any(s.name == "AdvisoryService" for s in f.service) for f in files),
              "reflection serves annulus/v1/advisory.proto (%d files)" % len(files))
        stream_rig_frames(stub, advisory_pb2)
        channel.close()
    finally:
        proc.send_signal(signal.SIGTERM)
        try:
            rc = proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            proc.kill()
            rc = -9
        check(rc == 0, "annulus serve exits 0 on SIGTERM (got %s)" % rc)
    if FAILURES:
        print("%d check(s) failed" % len(FAILURES))
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
