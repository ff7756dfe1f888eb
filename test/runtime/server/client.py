#!/usr/bin/env python3
"""A small process-control client for `labseq serve` (Python 3 standard library only).

Connects (plain TCP or TLS), authenticates with the token file, takes the control lock, invokes a
function (the full SampleManagement sequence by default), prints every progress notification and
the result. Exit code 0 when the execution finished, 1 when it failed, 2 on a protocol error.

  client.py --port 7878 --token-file labseq.journal.token [--tls --ca cert.pem] [--function F]
"""
import argparse
import json
import socket
import ssl
import struct
import sys
import time


class Client:
    def __init__(self, host, port, tls=False, ca=None, timeout=30.0):
        sock = socket.create_connection((host, port), timeout=timeout)
        if tls:
            ctx = ssl.create_default_context(cafile=ca)
            sock = ctx.wrap_socket(sock, server_hostname=host)
        self.sock = sock
        self.next_id = 1
        self.notes = []

    def _read_exact(self, n):
        buf = b""
        while len(buf) < n:
            chunk = self.sock.recv(n - len(buf))
            if not chunk:
                raise ConnectionError("the server closed the connection")
            buf += chunk
        return buf

    def read(self):
        (length,) = struct.unpack(">I", self._read_exact(4))
        return json.loads(self._read_exact(length).decode("utf-8"))

    def send(self, obj):
        data = json.dumps(obj).encode("utf-8")
        self.sock.sendall(struct.pack(">I", len(data)) + data)

    def call(self, method, **params):
        rid = self.next_id
        self.next_id += 1
        self.send({"jsonrpc": "2.0", "id": rid, "method": method, "params": params})
        while True:
            msg = self.read()
            if msg.get("id") == rid:
                return msg
            if "method" in msg:
                self.notes.append(msg)

    def next_message(self):
        if self.notes:
            return self.notes.pop(0)
        return self.read()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--host", default="127.0.0.1")
    ap.add_argument("--port", type=int, default=7878)
    ap.add_argument("--token-file", required=True)
    ap.add_argument("--tls", action="store_true")
    ap.add_argument("--ca")
    ap.add_argument("--function", default="SampleManagement")
    ap.add_argument("--timeout", type=float, default=600.0, help="give up after this many seconds")
    a = ap.parse_args()

    with open(a.token_file) as f:
        token = f.read().strip()
    c = Client(a.host, a.port, a.tls, a.ca)
    r = c.call("auth", token=token)
    if "error" in r:
        print("auth refused:", r["error"]["message"])
        return 2
    r = c.call("functions.list")
    names = {f["name"]: f for f in r["result"]["functions"]}
    if a.function not in names:
        print("no function", a.function)
        return 2
    f = names[a.function]
    print("function %s: %s" % (a.function, f["summary"]))
    r = c.call("lock.acquire", timeout=120)
    if "error" in r:
        print("lock refused:", r["error"]["message"])
        return 2
    r = c.call("invoke", function=a.function, args=[])
    if "error" in r:
        print("invoke refused: %d %s" % (r["error"]["code"], r["error"]["message"]))
        return 1
    xid = r["result"]["execution"]
    print("execution %d: %s" % (xid, r["result"]["status"]))
    deadline = time.time() + a.timeout
    last = None
    lock_renew = time.time()
    c.sock.settimeout(5.0)
    while time.time() < deadline:
        if time.time() - lock_renew > 30:  # any call by the holder renews the lock
            c.call("ping")
            lock_renew = time.time()
        try:
            msg = c.next_message()
        except socket.timeout:
            continue
        method = msg.get("method")
        p = msg.get("params", {})
        if method == "progress":
            key = (p.get("step"), p.get("action"))
            if key != last:
                last = key
                rem = p.get("remaining_s")
                print("progress %s/%s %s remaining %s" % (p.get("step"), p.get("steps"), p.get("action", p.get("current")),
                                                          "%.1f s" % rem if isinstance(rem, (int, float)) else "?"))
        elif method == "execution" and p.get("execution") == xid and p.get("status") not in ("running", "paused", "waiting"):
            print("result: %s" % p["status"])
            if "error" in p:
                print("error: %d %s %s" % (p["error"]["code"], p["error"]["message"], json.dumps(p["error"].get("data", {}))))
            r = c.call("execution.get", execution=xid)
            print("execution.get: %s" % r["result"]["status"])
            r = c.call("state")
            print("state: %s" % " ".join("%s=%s" % kv for kv in sorted(r["result"]["attributes"].items())))
            c.call("lock.release")
            return 0 if p["status"] == "finished" else 1
    print("timeout")
    return 2


if __name__ == "__main__":
    sys.exit(main())
