"""A SiLA 2 client that knows only the standard (SiLA 2 Part B) and its feature definitions.

Python stubs are generated with Debian's grpc_tools.protoc from the .proto files the server's build
derives from the FDLs, and, for a feature the server makes at start, from the FDL that
GetFeatureDefinition returns (through the same FDL -> .proto mapping). Used by sila_client_test.py.
"""
import base64
import glob
import importlib
import os
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

import grpc

NS = "{http://www.sila-standard.org}"
LOCK_METADATA = "sila-org.silastandard-core-lockcontroller-v1-metadata-lockidentifier-bin"


def protoc(include_dirs, protos, out):
    """Python messages and gRPC stubs of `protos` into `out` (importable once `out` is on sys.path)."""
    os.makedirs(out, exist_ok=True)
    args = [sys.executable, "-m", "grpc_tools.protoc"] + [f"-I{d}" for d in include_dirs]
    args += [f"--python_out={out}", f"--grpc_python_out={out}"] + list(protos)
    run = subprocess.run(args, capture_output=True, text=True)
    if run.returncode != 0:
        raise RuntimeError(f"grpc_tools.protoc failed on {protos}: {run.stderr}")
    if out not in sys.path:
        sys.path.insert(0, out)
    importlib.invalidate_caches()


def generate_stubs(proto_dir, out):
    protos = sorted(glob.glob(os.path.join(proto_dir, "*.proto")))
    if not any(p.endswith("SiLAFramework.proto") for p in protos):
        raise RuntimeError(f"{proto_dir} holds no SiLAFramework.proto: is the server's build there?")
    protoc([proto_dir], protos, out)


def fdl_identity(fdl_text):
    """(fully qualified feature identifier, identifier, proto package) of an FDL, by Part B."""
    root = ET.fromstring(fdl_text)
    ident = root.find(NS + "Identifier").text.strip()
    originator, category = root.get("Originator"), root.get("Category", "none")
    major = root.get("FeatureVersion").split(".")[0]
    return (f"{originator}/{category}/{ident}/v{major}", ident,
            f"sila2.{originator}.{category}.{ident.lower()}.v{major}")


class SilaError(Exception):
    """A call answered with gRPC status ABORTED and a SiLAError (Part B's error mapping)."""

    def __init__(self, kind, identifier, message):
        super().__init__(f"{kind} {identifier}: {message}")
        self.kind, self.identifier, self.message = kind, identifier, message


def sila_error(rpc_error):
    if rpc_error.code() != grpc.StatusCode.ABORTED:
        raise AssertionError(f"not a SiLA error (gRPC {rpc_error.code()}): {rpc_error.details()}")
    fw = importlib.import_module("SiLAFramework_pb2")
    err = fw.SiLAError.FromString(base64.standard_b64decode(rpc_error.details()))
    kind = err.WhichOneof("error")
    body = getattr(err, kind)
    if kind == "definedExecutionError":
        return SilaError(kind, body.errorIdentifier, body.message)
    if kind == "validationError":
        return SilaError(kind, body.parameter, body.message)
    if kind == "frameworkError":
        return SilaError(kind, fw.FrameworkError.ErrorType.Name(body.errorType), body.message)
    return SilaError(kind, "", body.message)


class Client:
    """One channel to one SiLA server; `feature(name)` gives the stub and messages of a feature."""

    def __init__(self, target, root_pem=None, server_name=None):
        if root_pem is None:
            self.channel = grpc.insecure_channel(target)
        else:
            options = [("grpc.ssl_target_name_override", server_name)] if server_name else []
            self.channel = grpc.secure_channel(target, grpc.ssl_channel_credentials(root_certificates=root_pem), options)
        grpc.channel_ready_future(self.channel).result(timeout=20)
        self.fw = importlib.import_module("SiLAFramework_pb2")
        self.lock_id = None

    def feature(self, name):
        pb2 = importlib.import_module(f"{name}_pb2")
        grpc_mod = importlib.import_module(f"{name}_pb2_grpc")
        return getattr(grpc_mod, f"{name}Stub")(self.channel), pb2

    def metadata(self, lock_id="__mine__"):
        """The lock identifier as SiLA metadata (binary header of Metadata_LockIdentifier)."""
        ident = self.lock_id if lock_id == "__mine__" else lock_id
        if ident is None:
            return ()
        _, lc = self.feature("LockController")
        msg = lc.Metadata_LockIdentifier(LockIdentifier=self.fw.String(value=ident))
        return ((LOCK_METADATA, msg.SerializeToString()),)

    def call(self, feature, rpc, request=None, lock_id="__mine__", timeout=30, **fields):
        stub, pb2 = self.feature(feature)
        if request is None:
            request = getattr(pb2, f"{rpc}_Parameters")(**fields)
        try:
            return getattr(stub, rpc)(request, metadata=self.metadata(lock_id), timeout=timeout)
        except grpc.RpcError as e:
            raise sila_error(e) from None

    def get(self, feature, prop):
        # The lock identifier goes with every call but SiLAService's (which takes no metadata);
        # the server says which calls need it (Get_FCPAffectedByMetadata_LockIdentifier).
        return getattr(self.call(feature, f"Get_{prop}", lock_id=None if feature == "SiLAService" else "__mine__"), prop)

    def start(self, feature, command, lock_id="__mine__", **fields):
        """Starts an observable command; its CommandExecutionUUID."""
        return self.call(feature, command, lock_id=lock_id, **fields).commandExecutionUUID

    def info(self, feature, command, uuid, timeout=600):
        stub, _ = self.feature(feature)
        return getattr(stub, f"{command}_Info")(uuid, timeout=timeout)

    def intermediate(self, feature, command, uuid, timeout=600):
        stub, _ = self.feature(feature)
        return getattr(stub, f"{command}_Intermediate")(uuid, timeout=timeout)

    def result(self, feature, command, uuid):
        stub, _ = self.feature(feature)
        try:
            return getattr(stub, f"{command}_Result")(uuid, timeout=30)
        except grpc.RpcError as e:
            raise sila_error(e) from None

    def wait_finished(self, feature, command, uuid, timeout=600):
        """Follows the execution info to the end; the last ExecutionInfo and all progress values seen."""
        status = self.fw.ExecutionInfo.CommandStatus
        progress, last = [], None
        for info in self.info(feature, command, uuid, timeout=timeout):
            last = info
            if info.HasField("progressInfo"):
                progress.append(info.progressInfo.value)
            if info.commandStatus in (status.finishedSuccessfully, status.finishedWithError):
                break
        return last, progress

    def wait_status(self, feature, command, uuid, predicate, timeout=60):
        """The first ExecutionInfo for which predicate(info) holds."""
        deadline = time.monotonic() + timeout
        for info in self.info(feature, command, uuid, timeout=timeout):
            if predicate(info):
                return info
            if time.monotonic() > deadline:
                break
        raise AssertionError(f"{command} {uuid.value}: no such execution info within {timeout} s")
