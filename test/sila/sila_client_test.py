#!/usr/bin/python3
"""The SiLA 2 client test (issue 16): a client that knows only the standard runs the mission.

It starts `labseq serve` (TLS with the self-signed certificate kept beside the journal, the
simulated lab), finds it by mDNS (avahi-browse -rpt _sila._tcp: the instance named by the server
UUID, the CA from the ca0, ca1, ... records), connects trusting only that CA, reads and validates
every feature definition (xmllint against the standard's schema; the generated ones too), takes the
lock, runs SampleManagement as an observable command to the end, runs the Table II actions one at a
time (their own commands, in the mission's order), is refused without the lock and with a wrong lock
identifier, pauses, resumes, cancels, and presses the emergency stop. A second server, with no
D-Bus reachable, still serves and warns that it is not announced.

    sila_client_test.py --labseq BIN --protos DIR --fdl-to-proto PY --schema XSD --work DIR

Exit 0: all passed; 1: a check failed; 77: all passed but discovery could not be tested (no Avahi
daemon on this machine), said loudly.
"""
import argparse
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
import uuid as uuidlib

import sila_std
from sila_std import SilaError

FAILURES = []
SKIPPED = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what, flush=True)
    if not cond:
        FAILURES.append(what)
    return cond


def refused(fn, kind, identifier_suffix):
    """fn() must be refused with a SiLAError of `kind` whose identifier ends with the suffix."""
    try:
        fn()
    except SilaError as e:
        return e.kind == kind and e.identifier.endswith(identifier_suffix), str(e)
    return False, "not refused"


class Serve:
    """`labseq serve` as a child process; its start-up lines and stderr."""

    def __init__(self, labseq, work, name, extra=(), env=None):
        self.dir = os.path.join(work, name)
        shutil.rmtree(self.dir, ignore_errors=True)
        os.makedirs(self.dir)
        journal = os.path.join(self.dir, "lab.journal")
        db = ["--db", "scripts", "--db", "stdlib"]
        subprocess.run([labseq, "state", "init", "--journal", journal] + db, check=True, stdout=subprocess.DEVNULL)
        self.err_path = os.path.join(self.dir, "serve.err")
        self.proc = subprocess.Popen(
            [labseq, "serve", "--port", "0", "--sila-port", "0", "--journal", journal] + db + list(extra),
            stdout=subprocess.PIPE, stderr=open(self.err_path, "w"), text=True, env=env)
        self.lines = []
        self.sila = None
        listening = False
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            line = self.proc.stdout.readline()
            if not line:
                break
            self.lines.append(line.rstrip("\n"))
            m = re.match(r"labseq serve: SiLA 2 on (\S+):(\d+) \((TLS|plain)\)", line)
            if m:
                self.sila = (m.group(1), int(m.group(2)), m.group(3))
            listening = listening or line.startswith("labseq serve: listening on")
            if listening and self.sila:  # the two start-up lines, in either order
                break
        # Keep reading stdout so that the server never blocks on a full pipe.
        threading.Thread(target=lambda: [self.lines.append(l) for l in self.proc.stdout], daemon=True).start()

    def stderr(self):
        with open(self.err_path) as f:
            return f.read()

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


def browse(server_uuid, timeout=15):
    """The resolved `_sila._tcp` service named `server_uuid`: (port, {txt key: value}), or None."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        out = subprocess.run(["avahi-browse", "-rpt", "_sila._tcp"], capture_output=True, text=True).stdout
        for line in out.splitlines():
            f = line.split(";", 9)
            if len(f) == 10 and f[0] == "=" and f[3] == server_uuid and f[2] == "IPv4":
                txt = dict(s.split("=", 1) for s in re.findall(r'"([^"]*)"', f[9]) if "=" in s)
                return int(f[8]), txt
        time.sleep(0.3)
    return None


def avahi_running():
    return subprocess.run(["avahi-daemon", "--check"], capture_output=True).returncode == 0


def mission_calls(source):
    with open(os.path.join(source, "scripts", "SampleManagement.seq")) as f:
        return re.findall(r"^\s*call\s+(\w+)", f.read(), re.M)


def validate_fdl(path, schema):
    run = subprocess.run(["xmllint", "--noout", "--schema", schema, path], capture_output=True, text=True)
    return run.returncode == 0, run.stderr.strip()


def read_features(client, args, fdl_dir):
    """Every implemented feature's definition, validated; stubs for those the build does not know."""
    ids = [s.value for s in client.get("SiLAService", "ImplementedFeatures")]
    check(len(ids) >= 8, f"ImplementedFeatures lists {len(ids)} features: {ids}")
    os.makedirs(fdl_dir, exist_ok=True)
    known = {os.path.basename(p)[:-6] for p in os.listdir(args.protos) if p.endswith(".proto")}
    features = {}
    for fid in ids:
        fdl = client.call("SiLAService", "GetFeatureDefinition", lock_id=None,
                          FeatureIdentifier=client.fw.String(value=fid)).FeatureDefinition.value
        qualified, ident, _ = sila_std.fdl_identity(fdl)
        check(qualified == fid, f"GetFeatureDefinition({fid}) is the definition of {qualified}")
        path = os.path.join(fdl_dir, ident + ".sila.xml")
        with open(path, "w") as f:
            f.write(fdl)
        ok, err = validate_fdl(path, args.schema)
        check(ok, f"{ident}'s FDL validates against FeatureDefinition.xsd {err if not ok else ''}")
        if ident not in known:
            # A feature made at start: its .proto by the same Part B mapping the build uses.
            proto_dir = os.path.join(args.work, "generated_protos")
            os.makedirs(proto_dir, exist_ok=True)
            proto = os.path.join(proto_dir, ident + ".proto")
            subprocess.run([sys.executable, args.fdl_to_proto, path, proto], check=True)
            sila_std.protoc([proto_dir, args.protos], [proto], os.path.join(args.work, "py"))
        features[ident] = fdl
    try:
        client.call("SiLAService", "GetFeatureDefinition", lock_id=None,
                    FeatureIdentifier=client.fw.String(value="org.example/none/Nothing/v1"))
        check(False, "GetFeatureDefinition of an unknown feature is refused")
    except SilaError as e:
        check(e.identifier.endswith("UnimplementedFeature"), f"an unknown feature: {e}")
    return features


def observable_commands(fdl):
    import xml.etree.ElementTree as ET
    root = ET.fromstring(fdl)
    out = []
    for cmd in root.findall(sila_std.NS + "Command"):
        name = cmd.find(sila_std.NS + "Identifier").text.strip()
        if cmd.find(sila_std.NS + "Observable").text.strip() == "Yes":
            out.append((name, [p.find(sila_std.NS + "Identifier").text.strip() for p in cmd.findall(sila_std.NS + "Parameter")]))
    return out


def run_function(client, name, lock_id="__mine__"):
    return client.start("FunctionRunner", "RunFunction", lock_id=lock_id,
                        FunctionName=client.fw.String(value=name), Arguments=[])


def mission(client, args):
    """SampleManagement to its end, then the Table II actions one at a time."""
    fw = client.fw
    status = fw.ExecutionInfo.CommandStatus

    ok, why = refused(lambda: run_function(client, "SampleManagement", lock_id=None), "frameworkError", "INVALID_METADATA")
    check(ok, f"RunFunction without the lock identifier is refused: {why}")
    lock_id = str(uuidlib.uuid4())
    client.call("LockController", "LockServer", lock_id=None,
                LockIdentifier=fw.String(value=lock_id), Timeout=fw.Integer(value=600))
    client.lock_id = lock_id
    check(client.get("LockController", "IsLocked").value, "IsLocked after LockServer")
    ok, why = refused(lambda: run_function(client, "SampleManagement", lock_id="not-" + lock_id),
                      "definedExecutionError", "InvalidLockIdentifier")
    check(ok, f"RunFunction with a wrong lock identifier is refused: {why}")
    ok, why = refused(lambda: client.call("LockController", "LockServer", lock_id=None,
                                          LockIdentifier=fw.String(value="another"), Timeout=fw.Integer(value=60)),
                      "definedExecutionError", "ServerAlreadyLocked")
    check(ok, f"a second LockServer is refused: {why}")

    functions = {f.Name.value: f for f in client.get("FunctionRunner", "InvokableFunctions")}
    check("SampleManagement" in functions and "HoldTubePipette" in functions,
          f"InvokableFunctions lists SampleManagement and the actions ({len(functions)} functions)")
    if "HoldTubePipette" in functions:
        hold = functions["HoldTubePipette"]
        check([r.value for r in hold.Requirements] != [] and [c.value for c in hold.Changes] != [],
              f"HoldTubePipette's REQUIRES {[r.value for r in hold.Requirements]} and CHANGES {[c.value for c in hold.Changes]}")

    ok, why = refused(lambda: client.result("FunctionRunner", "RunFunction",
                                            fw.CommandExecutionUUID(value=str(uuidlib.uuid4()))),
                      "frameworkError", "INVALID_COMMAND_EXECUTION_UUID")
    check(ok, f"RunFunction_Result of an unknown execution: {why}")

    started = time.monotonic()
    execution = run_function(client, "SampleManagement")
    steps, actions = [], set()

    def follow():
        for r in client.intermediate("FunctionRunner", "RunFunction", execution):
            steps.append(r.Step.value)
            if r.Action.value:
                actions.add(r.Action.value)
    follower = threading.Thread(target=follow, daemon=True)
    follower.start()
    last, progress = client.wait_finished("FunctionRunner", "RunFunction", execution)
    follower.join(timeout=10)
    check(last is not None and last.commandStatus == status.finishedSuccessfully,
          f"SampleManagement finished successfully in {time.monotonic() - started:.1f} s")
    check(progress and progress == sorted(progress) and progress[-1] == 1.0,
          f"its progress rose to 1 ({len(progress)} execution infos)")
    result = client.result("FunctionRunner", "RunFunction", execution)
    check(result.Status.value == "finished" and result.Execution.value > 0,
          f"its result: execution {result.Execution.value}, {result.Status.value}")
    calls = mission_calls(args.source)
    check(len(steps) > 0 and max(steps) == len(calls), f"intermediate responses: steps up to {max(steps) if steps else 0} of {len(calls)}")
    check(set(calls) <= actions, f"the intermediate responses named every action ({len(actions)} of {len(set(calls))})")

    # The Table II actions, each a command of its own, one at a time in the mission's order.
    feature = next((n for n, fdl in args.features.items() if "HoldTubePipette" in dict(observable_commands(fdl))), None)
    if not check(feature is not None, f"a feature has the command HoldTubePipette: {feature}"):
        return
    commands = dict(observable_commands(args.features[feature]))
    check(set(calls) <= set(commands), f"{feature} has a command for each of the {len(set(calls))} Table II actions")
    for name in calls:
        if name not in commands:
            continue
        execution = client.start(feature, name)
        last, _ = client.wait_finished(feature, name, execution)
        good = last is not None and last.commandStatus == status.finishedSuccessfully
        check(good, f"{feature}.{name} ran to its end")
        if not good:
            try:
                client.result(feature, name, execution)
            except SilaError as e:
                print("     ", e)
            break


def pause_resume_cancel(client):
    fw = client.fw
    status = fw.ExecutionInfo.CommandStatus
    execution = run_function(client, "SampleManagement")
    client.wait_status("FunctionRunner", "RunFunction", execution,
                       lambda i: i.commandStatus == status.running and i.progressInfo.value > 0)
    uuid_param = lambda pb2: pb2.DataType_UUID(UUID=fw.String(value=execution.value))
    _, pause = client.feature("PauseController")
    client.call("PauseController", "Pause", request=pause.Pause_Parameters(CommandExecutionUUID=uuid_param(pause)))
    check(client.get("PauseController", "Paused").value, "Paused after Pause")
    time.sleep(0.3)  # what was under way when the pause came has settled
    before = client.wait_status("FunctionRunner", "RunFunction", execution, lambda i: True).progressInfo.value
    time.sleep(1.5)
    after = client.wait_status("FunctionRunner", "RunFunction", execution, lambda i: True).progressInfo.value
    check(after == before, f"paused: progress stays at {before:.3f} ({after:.3f} 1.5 s later)")
    ok, why = refused(lambda: client.call("PauseController", "Pause",
                                          request=pause.Pause_Parameters(CommandExecutionUUID=uuid_param(pause))),
                      "definedExecutionError", "InvalidCommandState")
    check(ok, f"pausing a paused execution is refused: {why}")
    client.call("PauseController", "Resume", request=pause.Resume_Parameters(CommandExecutionUUID=uuid_param(pause)))
    check(not client.get("PauseController", "Paused").value, "not Paused after Resume")
    resumed = client.wait_status("FunctionRunner", "RunFunction", execution,
                                 lambda i: i.progressInfo.value > after, timeout=60)
    check(resumed.progressInfo.value > after, f"resumed: progress moves on to {resumed.progressInfo.value:.3f}")

    _, cancel = client.feature("CancelController")
    client.call("CancelController", "CancelCommand",
                request=cancel.CancelCommand_Parameters(CommandExecutionUUID=uuid_param(cancel)))
    last, _ = client.wait_finished("FunctionRunner", "RunFunction", execution, timeout=60)
    check(last.commandStatus == status.finishedWithError, "cancelled: the execution finished with an error")
    ok, why = refused(lambda: client.result("FunctionRunner", "RunFunction", execution), "definedExecutionError", "Aborted")
    check(ok, f"the cancelled execution's result is the defined error Aborted: {why}")


def emergency_stop(client):
    fw = client.fw
    status = fw.ExecutionInfo.CommandStatus
    execution = run_function(client, "SampleManagement")
    client.wait_status("FunctionRunner", "RunFunction", execution,
                       lambda i: i.commandStatus == status.running and i.progressInfo.value > 0)
    # Any client may press it: without the lock identifier.
    client.call("EmergencyStopController", "EmergencyStop", lock_id=None, Reason=fw.String(value="client test"))
    last, _ = client.wait_finished("FunctionRunner", "RunFunction", execution, timeout=30)
    check(last.commandStatus == status.finishedWithError, "the emergency stop ended the running execution with an error")
    ok, why = refused(lambda: client.result("FunctionRunner", "RunFunction", execution), "definedExecutionError", "Aborted")
    check(ok, f"its result is the defined error Aborted: {why}")
    latched = next(iter(client.call("StateMachineService", "Subscribe_EmergencyStopLatched", lock_id=None)))
    check(latched.EmergencyStopLatched.value, "EmergencyStopLatched is true")
    ok, why = refused(lambda: run_function(client, "SampleManagement"), "definedExecutionError", "EmergencyStopLatched")
    check(ok, f"RunFunction while the stop is latched is refused: {why}")
    client.call("EmergencyStopController", "ResetEmergencyStop")
    latched = next(iter(client.call("StateMachineService", "Subscribe_EmergencyStopLatched", lock_id=None)))
    check(not latched.EmergencyStopLatched.value, "EmergencyStopLatched is false after the reset")


def connect(serve, args):
    """By discovery where an Avahi daemon runs (trusting the CA of the TXT records), else by the start-up line."""
    host, port, security = serve.sila
    cert_path = os.path.join(serve.dir, "sila-certificate.pem")
    if not avahi_running():
        print("SKIPPED: discovery: no Avahi daemon runs on this machine (start dbus and avahi-daemon)", flush=True)
        SKIPPED.append("discovery")
        with open(cert_path, "rb") as f:
            return sila_std.Client(f"localhost:{port}", root_pem=f.read())
    # The instance name is the server UUID; look for every _sila._tcp service on our port.
    found = None
    deadline = time.monotonic() + 15
    while found is None and time.monotonic() < deadline:
        out = subprocess.run(["avahi-browse", "-rpt", "_sila._tcp"], capture_output=True, text=True).stdout
        for line in out.splitlines():
            f = line.split(";", 9)
            if len(f) == 10 and f[0] == "=" and f[2] == "IPv4" and f[8] == str(port):
                found = f[3]
        if found is None:
            time.sleep(0.3)
    if not check(found is not None, f"avahi-browse finds a _sila._tcp service on port {port}: {found}"):
        return None
    _, txt = browse(found)
    lines, i = [], 0
    while f"ca{i}" in txt:
        lines.append(txt[f"ca{i}"])
        i += 1
    ca = ("\n".join(lines) + "\n").encode()
    with open(cert_path, "rb") as f:
        check(ca == f.read(), f"the TXT records ca0..ca{i - 1} carry the server's certificate")
    check(all(k in txt for k in ("version", "server_name", "description")), f"TXT version, server_name, description: {txt.get('server_name')}")
    client = sila_std.Client(f"localhost:{port}", root_pem=ca)
    check(client.get("SiLAService", "ServerUUID").value == found, f"the server's UUID is the instance name {found}")
    check(client.get("SiLAService", "ServerName").value == txt.get("server_name"), "ServerName is the TXT server_name")
    return client


def main():
    ap = argparse.ArgumentParser()
    for a in ("--labseq", "--protos", "--fdl-to-proto", "--schema", "--work"):
        ap.add_argument(a, required=True)
    ap.add_argument("--source", default=os.getcwd())
    args = ap.parse_args()
    shutil.rmtree(args.work, ignore_errors=True)
    sila_std.generate_stubs(args.protos, os.path.join(args.work, "py"))

    serve = Serve(args.labseq, args.work, "lab", ["--tick", "0.01", "--speed", "50"])
    try:
        if not check(serve.sila is not None and serve.sila[2] == "TLS", f"start-up line: {serve.lines}"):
            print(serve.stderr())
            return 1
        client = connect(serve, args)
        if client is None:
            return 1
        args.features = read_features(client, args, os.path.join(args.work, "fdl"))
        mission(client, args)
        pause_resume_cancel(client)
        client.call("LockController", "UnlockServer", lock_id=None, LockIdentifier=client.fw.String(value=client.lock_id))
        check(not client.get("LockController", "IsLocked").value, "not IsLocked after UnlockServer")
    finally:
        serve.stop()

    # The emergency stop on a fresh lab (the cancelled run left this one's state mid-mission).
    serve = Serve(args.labseq, args.work, "estop", ["--tick", "0.01", "--speed", "20"])
    try:
        client = sila_std.Client(f"localhost:{serve.sila[1]}", root_pem=open(os.path.join(serve.dir, "sila-certificate.pem"), "rb").read())
        lock_id = str(uuidlib.uuid4())
        client.call("LockController", "LockServer", lock_id=None, LockIdentifier=client.fw.String(value=lock_id), Timeout=client.fw.Integer(value=600))
        client.lock_id = lock_id
        emergency_stop(client)
    finally:
        serve.stop()

    # No D-Bus, so no Avahi: the server serves without discovery and says so.
    env = dict(os.environ, DBUS_SYSTEM_BUS_ADDRESS="unix:path=/nonexistent/labseq-no-dbus")
    serve = Serve(args.labseq, args.work, "nodaemon", ["--plain"], env=env)
    try:
        check(serve.sila is not None, f"without a daemon the server starts: {serve.lines}")
        if serve.sila:
            client = sila_std.Client(f"localhost:{serve.sila[1]}")
            check(client.get("SiLAService", "ServerName").value != "", "and serves SiLA 2")
        time.sleep(0.2)
        err = serve.stderr()
        check("no Avahi daemon reachable" in err, f"and warns: {err.strip().splitlines()}")
    finally:
        serve.stop()

    if FAILURES:
        print(f"{len(FAILURES)} checks failed:\n  " + "\n  ".join(FAILURES))
        return 1
    if SKIPPED:
        print("SKIPPED (loudly): " + ", ".join(SKIPPED))
        return 77
    return 0


if __name__ == "__main__":
    sys.exit(main())
