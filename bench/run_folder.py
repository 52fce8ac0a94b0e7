"""A benchmark run's folder: bench/results/<date>_<study>/, the files it holds and its manifest.md.

Every study (scripts/simulate's, bench/*.py, bench/wire_encodings.sh) writes into a new folder of
its own, or into the one --out names; a folder that exists already is written into only with
--force, and a file git tracks is never overwritten without it. manifest.md says what produced
the folder (command, commit, machine, date) and what each file holds; bench/README.md describes
the layout.

    from run_folder import RunFolder, add_options
    add_options(parser)                       # --out DIR, --force
    run = RunFolder("auto-matrix", args.out, args.force)
    run.tee("table.md", "the Markdown table the script printed")
    path = run.file("results.json", "every case's medians")

`python3 bench/run_folder.py new STUDY [--out DIR] [--force] -- COMMAND...` makes the folder,
prints its path and writes the manifest for COMMAND (for shell scripts); `... add DIR NAME WHAT`
lists a file in DIR's manifest.
"""
import atexit
import datetime
import glob
import os
import shlex
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RESULTS = os.path.join(ROOT, "bench", "results")
MANIFEST = "manifest.md"


def add_options(parser, study_hint="<study>"):
    parser.add_argument("--out", metavar="DIR",
                        help=f"folder for the results and their manifest.md (default: a new bench/results/<date>_{study_hint}/)")
    parser.add_argument("--force", action="store_true",
                        help="write into an --out folder that exists, and over files that git tracks")


def fail(message):
    sys.exit(f"{shown(sys.argv[0])}: error: {message}")


def _git(*args):
    try:
        r = subprocess.run(["git", "-C", ROOT] + list(args), capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired):
        return None
    return r.stdout if r.returncode == 0 else None


def is_tracked(path):
    """Whether git tracks the file at path (False outside a checkout)."""
    return _git("ls-files", "--error-unmatch", "--", os.path.abspath(path)) is not None


def refuse_tracked(path, force, option="--json"):
    """A result file a user named (e.g. --json FILE): never over one that git tracks unless --force."""
    if path and os.path.exists(path) and is_tracked(path) and not force:
        fail(f"{option} {path}: git tracks that file; name another one, or add --force to overwrite it")


def refuse_tracked_folder(path, force, option="--json-dir"):
    """A folder a user named for results: never one that holds files git tracks unless --force."""
    if path and os.path.isdir(path) and (_git("ls-files", "--", os.path.abspath(path)) or "").strip() and not force:
        fail(f"{option} {path}: git tracks files in that folder; name another one, or add --force to write into it")


def commit_line():
    sha = _git("rev-parse", "--short=12", "HEAD")
    if sha is None:
        return "unknown (not a git checkout)"
    line = f"`{sha.strip()}` ({_git('log', '-1', '--format=%ad %s', '--date=short').strip()})"
    changed = _git("status", "--porcelain", "--untracked-files=no")
    if changed:
        names = [entry[3:] for entry in changed.splitlines()]  # "XY path"
        shown = ", ".join(names[:10]) + (f" and {len(names) - 10} more" if len(names) > 10 else "")
        line += f", with uncommitted changes to {shown}"
    return line


def _first(path, key, sep):
    """The value of the first `key<sep>value` line of a file such as /proc/cpuinfo."""
    try:
        with open(path) as f:
            for text in f:
                if text.startswith(key) and sep in text:
                    return text.split(sep, 1)[1].strip().strip('"')
    except OSError:
        pass
    return None


def machine_line():
    cpu = _first("/proc/cpuinfo", "model name", ":") or "unknown CPU"
    family, model = _first("/proc/cpuinfo", "cpu family", ":"), _first("/proc/cpuinfo", "model\t", ":")
    if family and model:
        cpu += f" (family {family} model {model})"
    mem = _first("/proc/meminfo", "MemTotal", ":")
    gib = f", {int(mem.split()[0]) / 2 ** 20:.0f} GiB" if mem else ""
    system = _first("/etc/os-release", "PRETTY_NAME", "=") or sys.platform
    load = ", load average {:.2f} at the start (other work on the machine shows here)".format(os.getloadavg()[0])
    return f"{cpu}, {os.cpu_count()} CPUs{gib}; {system}{load}"


def shown(path):
    """A path as messages and manifests write it: relative to the repository root where it lies inside."""
    path = os.path.abspath(path)
    return os.path.relpath(path, ROOT) if path.startswith(ROOT + os.sep) else path


def command_line(argv=None):
    argv = list(sys.argv if argv is None else argv)
    if os.path.exists(argv[0]):  # a script named from the current folder: as from the repository root
        argv[0] = shown(argv[0])
    return shlex.join(argv)


class RunFolder:
    """The folder of one run: made when the run starts, its manifest rewritten whenever a file is
    listed (so that a run stopped half-way still says what it holds)."""

    def __init__(self, study, out=None, force=False, command=None, notes=(), results=RESULTS):
        self.study = study
        self.force = force
        if out:
            self.path = os.path.abspath(out)
            if os.path.exists(self.path) and not force:
                fail(f"--out {out} exists; name a new folder, or add --force to write into it")
            os.makedirs(self.path, exist_ok=True)
        else:
            self.path = self._new_folder(results, study)
        self.files = []  # (name, what), in the order they were listed
        self.notes = list(notes)
        self.command = command or command_line()
        self.started = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
        self.commit = commit_line()
        self.machine = machine_line()
        manifest = os.path.join(self.path, MANIFEST)
        # An earlier run's manifest in a folder written into with --force stays, above this one's.
        self.earlier = ""
        if os.path.exists(manifest):
            with open(manifest) as f:
                self.earlier = f.read().rstrip() + "\n\n"
        self.write_manifest()

    @staticmethod
    def _new_folder(results, study):
        base = os.path.join(results, datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d") + "_" + study)
        for n in range(1, 1000):
            path = base if n == 1 else f"{base}-{n}"
            try:
                os.makedirs(path)
                return path
            except FileExistsError:
                continue
        fail(f"{base}: 999 folders of that name exist already; give --out DIR")

    def file(self, name, what):
        """The path of a file of this run, listed in the manifest."""
        path = os.path.join(self.path, name)
        if name not in (n for n, _ in self.files):
            self.files.append((name, what))
            self.write_manifest()
        return path

    def note(self, text):
        self.notes.append(text)
        self.write_manifest()

    def tee(self, name, what):
        """Everything printed from now on also goes into the file `name` of this run."""
        copy = open(self.file(name, what), "w", buffering=1)  # line by line: a long run's file grows as it goes
        tee = _Tee(sys.stdout, copy)
        sys.stdout = tee

        def close():
            if sys.stdout is tee:
                sys.stdout = tee.stream
            copy.close()
        atexit.register(close)
        return self

    def relpath(self, path=None):
        return shown(path or self.path)

    def write_manifest(self):
        lines = [f"# {os.path.basename(self.path)}", "",
                 f"- **Command:** `{self.command}` (from the repository root)",
                 f"- **Commit:** {self.commit}",
                 f"- **Machine:** {self.machine}",
                 f"- **Started:** {self.started}"]
        lines += [f"- **Note:** {n}" for n in self.notes]
        lines += ["", "| file | what it holds |", "|---|---|"]
        lines += [f"| `{name}` | {what} |" for name, what in self.files]
        partial = os.path.join(self.path, f".{MANIFEST}.{os.getpid()}")
        with open(partial, "w") as f:
            f.write(self.earlier + "\n".join(lines) + "\n")
        os.replace(partial, os.path.join(self.path, MANIFEST))


class _Tee:
    def __init__(self, stream, copy):
        self.stream, self.copy = stream, copy

    def write(self, text):
        self.stream.write(text)
        self.copy.write(text)
        return len(text)

    def flush(self):
        self.stream.flush()
        self.copy.flush()

    def __getattr__(self, name):
        return getattr(self.stream, name)


def listed(folder):
    """The file names and patterns a manifest's table lists (for the checks in tests/docs/)."""
    names = []
    with open(os.path.join(folder, MANIFEST)) as f:
        for line in f:
            if line.startswith("| `"):
                names.append(line.split("`")[1])
    return names


def unlisted(folder):
    """Files of a results folder that its manifest does not list (by name or glob pattern)."""
    patterns = listed(folder) + [MANIFEST]
    covered = {os.path.normpath(p) for pattern in patterns for p in glob.glob(os.path.join(folder, pattern))}
    return sorted(os.path.relpath(p, folder) for p in glob.glob(os.path.join(folder, "**", "*"), recursive=True)
                  if os.path.isfile(p) and os.path.normpath(p) not in covered)


def main(argv):
    """For shell scripts: `new STUDY [--out DIR] [--force] -- COMMAND...`, `add DIR NAME WHAT`."""
    import argparse
    ap = argparse.ArgumentParser(prog="bench/run_folder.py", description=main.__doc__)
    sub = ap.add_subparsers(dest="what", required=True)
    n = sub.add_parser("new")
    n.add_argument("study")
    add_options(n)
    a = sub.add_parser("add")
    a.add_argument("folder")
    a.add_argument("name")
    a.add_argument("description")
    command = argv[argv.index("--") + 1:] if "--" in argv else []
    args = ap.parse_args(argv[:argv.index("--")] if "--" in argv else argv)
    if args.what == "new":
        if command:
            sys.argv[0] = command[0]  # errors name the script that asked
        run = RunFolder(args.study, args.out, args.force, command=command_line(command) if command else None)
        print(run.path)
        return
    manifest = os.path.join(args.folder, MANIFEST)
    if not os.path.exists(manifest):
        fail(f"{args.folder} has no {MANIFEST}; make the folder with `bench/run_folder.py new STUDY`")
    with open(manifest) as f:
        text = f.read()
    if f"| `{args.name}` |" not in text:
        with open(manifest, "a") as f:
            f.write(f"| `{args.name}` | {args.description} |\n")


if __name__ == "__main__":
    main(sys.argv[1:])
