#!/usr/bin/env python3
"""The study's local server (Python standard library only).

    python3 study/server.py [--stimuli DIR] [--results DIR] [--port 8000] [--host 127.0.0.1]

Serves the experiment (study/web), the stimuli (DIR, under /stimuli/), and takes the results:

    GET  /api/participant?id=ID       {"exists": true|false, "file": "ID.csv"}
    POST /api/results?participant=ID  body: the CSV; saved as RESULTS/ID.csv, created exclusively:
                                      an existing file is never overwritten -- the new one is
                                      saved as ID.2.csv (ID.3.csv, ...) and the answer says so:
                                      201 {"saved_as": "ID.2.csv", "renamed": true}

The first line it prints is "serving on http://HOST:PORT/" (with --port 0, a free port).
"""
from __future__ import annotations

import argparse
import json
import os
import posixpath
import re
import sys
import urllib.parse
from http import HTTPStatus
from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer

HERE = os.path.dirname(os.path.abspath(__file__))
ID_RE = re.compile(r"^[A-Za-z0-9_-]{1,64}$")
MAX_BODY = 20 * 1024 * 1024


def save_exclusive(folder: str, participant: str, data: bytes):
    """Write data to folder/participant.csv, or the first free participant.N.csv; never overwrite."""
    os.makedirs(folder, exist_ok=True)
    n = 1
    while True:
        name = f"{participant}.csv" if n == 1 else f"{participant}.{n}.csv"  # "." is not in ids: no clash
        path = os.path.join(folder, name)
        try:
            fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        except FileExistsError:
            n += 1
            continue
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        return name, n > 1


class Handler(SimpleHTTPRequestHandler):
    web_root = os.path.join(HERE, "web")
    stimuli_root = os.path.join(HERE, "out", "example")
    results_root = os.path.join(HERE, "results")

    def log_message(self, fmt, *args):  # quieter: only errors and results
        if getattr(self.server, "verbose", False):
            super().log_message(fmt, *args)

    def end_headers(self):
        self.send_header("Cache-Control", "no-store")
        super().end_headers()

    def translate_path(self, path):
        path = urllib.parse.unquote(urllib.parse.urlsplit(path).path)
        parts = [p for p in posixpath.normpath(path).split("/") if p and p not in (".", "..")]
        if parts and parts[0] == "stimuli":
            root, parts = self.stimuli_root, parts[1:]
        else:
            root = self.web_root
        full = os.path.realpath(os.path.join(root, *parts))
        base = os.path.realpath(root)
        if full != base and not full.startswith(base + os.sep):
            return os.path.join(base, "__outside__")
        return full

    def list_directory(self, path):
        self.send_error(HTTPStatus.NOT_FOUND, "no directory listings")
        return None

    def _json(self, status, obj):
        body = json.dumps(obj).encode()
        self.send_response(status)
        self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        self.wfile.write(body)

    def do_GET(self):
        url = urllib.parse.urlsplit(self.path)
        if url.path == "/api/participant":
            q = urllib.parse.parse_qs(url.query)
            pid = (q.get("id") or [""])[0]
            if not ID_RE.match(pid):
                return self._json(400, {"error": "participant id: 1-64 letters, digits, - or _"})
            name = f"{pid}.csv"
            return self._json(200, {"exists": os.path.exists(os.path.join(self.results_root, name)), "file": name})
        return super().do_GET()

    def do_HEAD(self):
        return super().do_HEAD()

    def do_POST(self):
        url = urllib.parse.urlsplit(self.path)
        if url.path != "/api/results":
            return self._json(404, {"error": "unknown endpoint"})
        q = urllib.parse.parse_qs(url.query)
        pid = (q.get("participant") or [""])[0]
        if not ID_RE.match(pid):
            return self._json(400, {"error": "participant id: 1-64 letters, digits, - or _"})
        try:
            length = int(self.headers.get("Content-Length", "0"))
        except ValueError:
            length = -1
        if length <= 0 or length > MAX_BODY:
            return self._json(400, {"error": f"body must be 1 byte to {MAX_BODY} bytes of CSV"})
        data = self.rfile.read(length)
        first = data.split(b"\n", 1)[0].decode("utf-8", "replace")
        if not first.startswith("participant,"):
            return self._json(400, {"error": "not a results CSV (its header must start with 'participant,')"})
        name, renamed = save_exclusive(self.results_root, pid, data)
        print(f"saved {os.path.join(self.results_root, name)}" + (" (the id had a file already)" if renamed else ""),
              flush=True)
        return self._json(201, {"saved_as": name, "renamed": renamed})


def main(argv=None):
    ap = argparse.ArgumentParser(description="Serve the depth-of-field study and collect its results")
    ap.add_argument("--stimuli", default=os.path.join(HERE, "out", "example"),
                    help="folder with manifest.json and the stimuli (default study/out/example)")
    ap.add_argument("--results", default=os.path.join(HERE, "results"), help="folder for the CSVs (default study/results)")
    ap.add_argument("--web", default=os.path.join(HERE, "web"), help=argparse.SUPPRESS)
    ap.add_argument("--host", default="127.0.0.1")
    ap.add_argument("--port", type=int, default=8000)
    ap.add_argument("--verbose", action="store_true", help="log every request")
    a = ap.parse_args(argv)
    if not os.path.exists(os.path.join(a.stimuli, "manifest.json")):
        print(f"study server: warning: {a.stimuli}/manifest.json does not exist; generate stimuli first "
              "(python3 study/generate_stimuli.py study/config/example.json)", file=sys.stderr)
    if not os.path.exists(os.path.join(a.web, "dist", "experiment.js")):
        print("study server: warning: study/web/dist/experiment.js is missing; run npm ci && npm run build in study/web "
              "(scripts/study-serve does)", file=sys.stderr)
    Handler.web_root = os.path.abspath(a.web)
    Handler.stimuli_root = os.path.abspath(a.stimuli)
    Handler.results_root = os.path.abspath(a.results)
    httpd = ThreadingHTTPServer((a.host, a.port), Handler)
    httpd.verbose = a.verbose
    host, port = httpd.server_address[:2]
    print(f"serving on http://{host}:{port}/", flush=True)
    print(f"  stimuli {Handler.stimuli_root}\n  results {Handler.results_root}", flush=True)
    try:
        httpd.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        httpd.server_close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
