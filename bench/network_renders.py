#!/usr/bin/python3
"""scrim's compositors against IceT's over a network stack (issue 30's two-host target): the
emulated two-host cluster of ../shared/tools/netns-cluster (two network namespaces joined by a
veth pair, shaped to --rate; Open MPI over TCP, two ranks a "host", both on this machine's cores),
a real render's partial images, every encoding, frame by frame (--interleave), --runs times; per
run the best scrim compositor and TOD-Tree's best over IceT's best strategy, and their medians.
Needs root (it makes the namespaces, and removes them at the end).

  /usr/bin/python3 bench/network_renders.py [--volume data/headsq/quarter.nhdr] [--sizes 1024,2048]
      [--runs 3] [--frames 8] [--rate 10gbit] [--mca mpi_yield_when_idle=1] [--hosts named|shared]
      [--bench-args "..."] [--calibrate] [--slots 2] [--compositors LIST]

--mca lists Open MPI settings to run under, alternated run by run: `;` separates the
alternatives, `,` the NAME=VALUE pairs of one, `default` is none. An mpirun setting applies to
every rank, and so to scrim and IceT alike. Both "hosts" share this machine's two cores while
each tells Open MPI it has two slots, so Open MPI does not know it is oversubscribed and its
waiting ranks spin, taking the core from the rank they wait for; `mpi_yield_when_idle=1` is what
it sets by itself when it knows, and the default here (`default` measures the spinning: every
frame 3-5x as long, IceT's more than scrim's).

--hosts says what the two "hosts" are to Open MPI:
  named (the default): each namespace has a host name of its own (a UTS namespace, through
    bench/netns_named_agent), so Open MPI sees two nodes, as on a cluster: its ranks of one host
    talk through shared memory (btl vader), the hosts over TCP on the shaped link, and TOD-Tree's
    node window spans the ranks of one host.
  shared: both carry this machine's host name (../shared/tools/netns-cluster/agent), and every
    message goes over TCP (btl tcp,self), inside a host too. Open MPI then cannot tell the hosts
    apart (MPI_Comm_split_type gives the ranks inconsistent node groups, and MPI_Win_allocate_shared
    crashed inside Open MPI 4.1.4's TCP transport), so TOD-Tree runs with --tod-no-window.
--slots is the ranks a host (2: P = 4; 4: P = 8, four to a host on the two shared cores);
--compositors the composite-bench list (the default: every ordered strategy of both sides).
--bench-args adds composite-bench options to every run (e.g. "--r 2 --k 2": TOD-Tree's localities
the two hosts). --calibrate first runs scrim calibrate with one rank a host, as the README tells a
cluster's user to, and passes the link's alpha, beta, gamma to every run (--params).

What it prints goes into a new bench/results/<date>_network-renders/ (table.md, runs.json, with
its manifest.md), or into --out DIR.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import run_folder  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCRIM = os.path.join(ROOT, "build", "bin", "scrim")
CLUSTER = os.path.normpath(os.path.join(ROOT, "..", "shared", "tools", "netns-cluster"))
COMPOSITORS = "tod-tree,radix-k,direct-send,serial-direct-send,binary-swap,icet:direct,icet:sequential-automatic,icet:reduce"


def mca_args(setting):
    if setting == "default":
        return []
    return [a for pair in setting.split(",") for a in ["--mca", *pair.split("=", 1)]]


ENV = dict(os.environ, OMP_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")


def mpirun(hosts, setting, slots):
    """mpirun from host A's namespace over both hosts, `slots` ranks each."""
    if hosts == "named":  # mpirun in host A's namespace under host A's name too
        start = ["ip", "netns", "exec", "scrimA", "unshare", "--uts", "/bin/sh", "-c", 'hostname scrimA && exec "$@"', "sh"]
        agent, btl = os.path.join(ROOT, "bench", "netns_named_agent"), "tcp,vader,self"
    else:
        start = ["ip", "netns", "exec", "scrimA"]
        agent, btl = os.path.join(CLUSTER, "agent"), "tcp,self"
    return [*start, "mpirun", "--mca", "plm_rsh_agent", agent,
            "--mca", "btl", btl, "--mca", "btl_tcp_if_include", "10.77.0.0/24", "--mca", "oob_tcp_if_include",
            "10.77.0.0/24", *mca_args(setting), "-x", "OMPI_ALLOW_RUN_AS_ROOT", "-x", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "-x", "OMP_NUM_THREADS",
            "--host", f"10.77.0.1:{slots},10.77.0.2:{slots}", "-np", str(2 * slots)]


def calibrate(hosts, setting, path):
    """scrim calibrate with one rank a host: the link's alpha and beta, as a cluster's user measures them."""
    subprocess.run([*mpirun(hosts, setting, 1), SCRIM, "calibrate", "-o", path, "--threads", "1"], check=True, env=ENV,
                   stdout=subprocess.DEVNULL, stdin=subprocess.DEVNULL, timeout=300)


def one_run(volume, size, frames, setting, hosts, bench_args, slots=2, compositors=COMPOSITORS):
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "r.json")
        window = ["--tod-no-window"] if hosts == "shared" else []
        cmd = [*mpirun(hosts, setting, slots), SCRIM, "composite-bench", "--size", f"{size}x{size}",
               "--source", f"render:{volume}", "--compositors", compositors, "--encodings", "dense,sparse,auto",
               "--frames", str(frames), "--interleave", "--json", out, *window, *bench_args]
        subprocess.run(cmd, check=True, env=ENV, stdout=subprocess.DEVNULL, stdin=subprocess.DEVNULL, timeout=900)
        return json.load(open(out))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--volume", default="data/headsq/quarter.nhdr")
    ap.add_argument("--sizes", default="1024,2048")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--frames", type=int, default=8)
    ap.add_argument("--rate", default="10gbit", help="the veth pair's rate (tc tbf)")
    ap.add_argument("--mca", default="mpi_yield_when_idle=1",
                    help="Open MPI settings to alternate run by run: 'default;NAME=VALUE,NAME=VALUE;…'")
    ap.add_argument("--hosts", choices=["named", "shared"], default="named",
                    help="named: two nodes to Open MPI (shared memory inside a host); shared: one, all TCP")
    ap.add_argument("--slots", type=int, default=2, help="ranks a host (P = 2 × slots)")
    ap.add_argument("--compositors", default=COMPOSITORS, help="composite-bench's --compositors")
    ap.add_argument("--bench-args", default="", help="more composite-bench options for every run, e.g. '--r 2 --k 2'")
    ap.add_argument("--calibrate", action="store_true",
                    help="first measure alpha, beta, gamma over the link (scrim calibrate, one rank a host) and give "
                         "them to every run (--params): scrim's choices then price the network, not shared memory")
    run_folder.add_options(ap, "network-renders")
    args = ap.parse_args()
    if os.geteuid() != 0:
        run_folder.fail("the emulated cluster needs root (network namespaces); run it as root")
    volume = os.path.abspath(args.volume) if os.path.exists(args.volume) else args.volume
    folder = run_folder.RunFolder("network-renders", args.out, args.force)
    folder.tee("table.md", "the table the script printed: per size, each run's IceT best, scrim best and the ratios")
    subprocess.run([os.path.join(CLUSTER, "up.sh"), args.rate], check=True)
    everything = []
    bench_args = args.bench_args.split()
    try:
        modes = args.mca.split(";")
        if args.calibrate:
            path = folder.file("calibration.json", "scrim calibrate over the link (one rank a host): the --params of every run")
            calibrate(args.hosts, modes[0], path)
            bench_args += ["--params", path]
            m = json.load(open(path))
            print(f"calibrated over the link: alpha {m['alpha_s']:.3g} s, beta {m['beta_s_per_pixel']:.3g} s/pixel, "
                  f"gamma {m['gamma_s_per_pixel']:.3g} s/pixel\n")
        print("| image | Open MPI settings | run | IceT best ms | scrim best ms | scrim / IceT | TOD-Tree / IceT |")
        print("|---|---|---|---|---|---|---|")
        for size in map(int, args.sizes.split(",")):
            ratios = {m: [] for m in modes}
            tod_ratios = {m: [] for m in modes}
            for run in range(1, args.runs + 1):
                for mode in modes:
                    rows = one_run(volume, size, args.frames, mode, args.hosts, bench_args, args.slots, args.compositors)
                    everything.append({"size": size, "mca": mode, "run": run, "rows": rows})
                    t = {r["label"]: r["median_s"] for r in rows}
                    icet = min((k for k in t if k.startswith("icet:")), key=t.get)
                    scrim = min((k for k in t if not k.startswith("icet:")), key=t.get)
                    tod = min((k for k in t if k.startswith("tod-tree")), key=t.get)
                    ratios[mode].append(t[scrim] / t[icet])
                    tod_ratios[mode].append(t[tod] / t[icet])
                    print(f"| {size}² | {mode} | {run} | {1e3 * t[icet]:.1f} ({icet}) | {1e3 * t[scrim]:.1f} ({scrim}) | "
                          f"{ratios[mode][-1]:.2f} | {tod_ratios[mode][-1]:.2f} |", flush=True)
            for mode in modes:
                print(f"| {size}² | {mode} | median | | | **{statistics.median(ratios[mode]):.2f}** | "
                      f"**{statistics.median(tod_ratios[mode]):.2f}** |")
    finally:
        subprocess.run([os.path.join(CLUSTER, "down.sh")], check=False)
        with open(folder.file("runs.json", "every run's composite-bench JSON, by size"), "w") as f:
            json.dump(everything, f)


if __name__ == "__main__":
    main()
