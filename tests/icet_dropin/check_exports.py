#!/usr/bin/env python3
"""The drop-in libraries carry IceT's SONAMEs and export IceT's interface, and nothing else.

    check_exports.py --ours DIR --headers DIR

Checks that libvtkIceT{Core,MPI,GL}-pv5.11.so.1 in DIR have those SONAMEs; that together they
define every function declared in IceT.h, IceTMPI.h and IceTGL.h, every function ParaView 5.11's
libvtkRemotingViews imports from IceT (the 36 found with nm, and what the installed one imports
where ParaView is installed); and that they export no symbol outside IceT's names.
"""
import argparse
import os
import re
import subprocess
import sys

LIBRARIES = ["libvtkIceTCore-pv5.11.so.1", "libvtkIceTMPI-pv5.11.so.1", "libvtkIceTGL-pv5.11.so.1"]
PARAVIEW_IMPORTS = """icetAddTile icetBoundingBoxd icetBoundingVertices icetCompositeMode icetCompositeOrder
icetCopyState icetCreateContext icetDataReplicationGroupColor icetDestroyContext icetDisable icetDrawCallback
icetDrawFrame icetEnable icetGetDoublev icetGetIntegerv icetImageCopyColorf icetImageCopyColorub icetImageCopyDepthf
icetImageGetColorFormat icetImageGetColorf icetImageGetColorub icetImageGetDepthFormat icetImageGetDepthf
icetImageGetHeight icetImageGetNumPixels icetImageGetWidth icetPhysicalRenderSize icetResetTiles icetSetColorFormat
icetSetContext icetSetDepthFormat icetStrategy icetGLInitialize icetGLIsInitialized icetCreateMPICommunicator
icetDestroyMPICommunicator""".split()
REMOTING_VIEWS = "/usr/lib/x86_64-linux-gnu/libvtkRemotingViews-pv5.11.so.1"


def symbols(path, *flags):
    out = subprocess.run(["nm", "-D", *flags, path], check=True, stdout=subprocess.PIPE, text=True).stdout
    return {line.split()[-1] for line in out.splitlines() if line.strip()}


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--ours", required=True)
    p.add_argument("--headers", required=True)
    a = p.parse_args()
    problems, exported = [], set()
    for lib in LIBRARIES:
        path = os.path.join(a.ours, lib)
        if not os.path.exists(path):
            sys.exit(f"{path} is missing: build the icet_dropin target")
        dynamic = subprocess.run(["readelf", "-d", path], check=True, stdout=subprocess.PIPE, text=True).stdout
        if f"Library soname: [{lib}]" not in dynamic:
            problems.append(f"{lib} does not carry the SONAME {lib}")
        mine = symbols(path, "--defined-only")
        stray = sorted(s for s in mine if not (s.startswith("icet") or s.startswith("scrim_icet_")))
        if stray:
            problems.append(f"{lib} exports symbols outside IceT's names: {' '.join(stray[:10])}")
        exported |= mine
    declared = set()
    for header in ["IceT.h", "IceTMPI.h", "IceTGL.h"]:
        text = open(os.path.join(a.headers, header)).read()
        declared |= set(re.findall(r"ICET(?:_GL|_MPI)?_EXPORT\s+[^;(]*?\b(icet\w+)\s*\(", text))
    wanted = declared | set(PARAVIEW_IMPORTS)
    if os.path.exists(REMOTING_VIEWS):
        wanted |= {s for s in symbols(REMOTING_VIEWS, "--undefined-only") if s.startswith("icet")}
    missing = sorted(wanted - exported)
    if missing:
        problems.append(f"not exported: {' '.join(missing)}")
    if len(declared) < 60:
        problems.append(f"only {len(declared)} functions found in IceT's headers in {a.headers}")
    if problems:
        print("\n".join(problems))
        sys.exit(1)
    print(f"{len(wanted)} functions (IceT's headers and ParaView's imports) exported under IceT's SONAMEs")


if __name__ == "__main__":
    main()
