#!/usr/bin/env python3
"""The Spack recipe (packaging/spack/packages/scrim/package.py) without Spack (issue 38).

It imports the recipe with a small stub of Spack's API (the directives record what they are
given; define/define_from_variant format arguments as Spack's CMakePackage does), checks the
variants the issue names, and for several variant choices takes exactly the arguments
cmake_args() returns and configures scrim with them in a fresh tree (as Spack's cmake phase
would, with CMAKE_INSTALL_PREFIX a temporary prefix), checking that each option the recipe sets
arrives in the cache with its value and that CMake uses every one.

    spack_recipe_test.py SOURCE_DIR            configure for each variant choice (the test)
    spack_recipe_test.py SOURCE_DIR --install  also build +netcdf (+mpi +openmp +hdf5 ~icet ~python
                                               ~cuda) with those arguments, install it, and run
                                               tests/embed/install_test.py on that build: the
                                               mini-apps against the installed package (slow: a
                                               whole build; scripts/check-spack-recipe)

The arguments Spack's CMakeBuilder adds to every package (std_cmake_args) come first, as there.
"""
import os
import re
import shutil
import time
import subprocess
import sys
import tempfile
import types
from pathlib import Path

SOURCE = Path(sys.argv[1]).resolve()
INSTALL = "--install" in sys.argv
RECIPE = SOURCE / "packaging" / "spack" / "packages" / "scrim" / "package.py"
failures = []


def check(condition, what):
    print(("ok   " if condition else "FAIL ") + what)
    if not condition:
        failures.append(what)


# --- a stub of spack.package ------------------------------------------------------------------
directives = []


def directive(kind):
    def record(*args, **kwargs):
        directives.append((kind, args, kwargs))
    return record


class Variant:
    def __init__(self, value):
        self.value = value


class Spec:
    """The variants of one concrete spec: `spec.satisfies("+hdf5")`, `"+hdf5" in spec`."""

    def __init__(self, values):
        self.values = values
        self.variants = {k: Variant(v) for k, v in values.items()}

    def satisfies(self, text):
        m = re.fullmatch(r"([+~])(\w+)", text)
        if not m:
            raise ValueError(f"the stub understands +variant and ~variant, not {text!r}")
        value = bool(self.values[m.group(2)])
        return value if m.group(1) == "+" else not value

    __contains__ = satisfies


class CMakePackage:
    run_tests = False

    def __init__(self, spec):
        self.spec = spec

    @staticmethod
    def define(name, value):
        # Spack's CMakeBuilder.define: bools are BOOL ON/OFF, lists are ;-joined STRINGs.
        if isinstance(value, bool):
            return f"-D{name}:BOOL={'ON' if value else 'OFF'}"
        if isinstance(value, (list, tuple)):
            return f"-D{name}:STRING={';'.join(map(str, value))}"
        return f"-D{name}:STRING={value}"

    def define_from_variant(self, name, variant):
        value = self.spec.values[variant]
        return self.define(name, value if isinstance(value, (bool, list, tuple)) else str(value))


class CudaPackage:
    pass


stub = types.ModuleType("spack.package")
for kind in ("version", "variant", "depends_on", "conflicts", "generator", "requires", "maintainers", "license",
             "patch", "provides", "extends", "resource"):
    setattr(stub, kind, directive(kind))
stub.CMakePackage, stub.CudaPackage = CMakePackage, CudaPackage
sys.modules["spack"] = types.ModuleType("spack")
sys.modules["spack.package"] = stub
namespace = {"__name__": "scrim_recipe"}
exec(compile(RECIPE.read_text(), str(RECIPE), "exec"), namespace)
Scrim = namespace["Scrim"]

variants = {args[0]: kwargs.get("default") for kind, args, kwargs in directives if kind == "variant"}
variants["cuda"], variants["cuda_arch"] = False, ("none",)  # CudaPackage's
for name in ("mpi", "openmp", "hdf5", "netcdf", "icet", "cuda"):
    check(name in variants, f"the recipe has the variant {name}")
check(issubclass(Scrim, CudaPackage), "the recipe is a CudaPackage (variants cuda and cuda_arch)")
conflicts = [args[0] for kind, args, _ in directives if kind == "conflicts"]
check("~mpi" in conflicts and "~openmp" in conflicts, "~mpi and ~openmp are refused with a reason")

# CMake's options: every -D the recipe passes must be one of them.
cmake_text = "\n".join(p.read_text() for p in SOURCE.rglob("CMakeLists.txt")
                       if not any(part.startswith("build") for part in p.relative_to(SOURCE).parts))
known = set(re.findall(r"option\((\w+)", cmake_text)) | set(re.findall(r"set\((\w+) [^)]*CACHE", cmake_text))
# Options of a branch not merged yet, which CMake reports unused and this test allows (none now).
pending: set[str] = set() - known


def cmake_args(**choice):
    values = dict(variants, **choice)
    return Scrim(Spec(values)).cmake_args()


def configure(args, build, prefix):
    # Spack's std_cmake_args (CMakeBuilder), then the recipe's.
    std = ["-G", "Ninja", f"-DCMAKE_INSTALL_PREFIX={prefix}", "-DCMAKE_BUILD_TYPE=Release",
           "-DCMAKE_INTERPROCEDURAL_OPTIMIZATION:BOOL=OFF", "-DCMAKE_VERBOSE_MAKEFILE:BOOL=ON",
           "-DCMAKE_INSTALL_RPATH_USE_LINK_PATH:BOOL=ON", f"-DCMAKE_INSTALL_RPATH:STRING={prefix}/lib;{prefix}/lib64",
           "-DCMAKE_FIND_FRAMEWORK:STRING=LAST"]
    cmd = ["cmake", "-S", str(SOURCE), "-B", str(build), *std, *args]
    # ccache as the launcher where it is installed (scripts/setup does not install it).
    launcher = {"CMAKE_CXX_COMPILER_LAUNCHER": "ccache", "CMAKE_C_COMPILER_LAUNCHER": "ccache"} if shutil.which("ccache") else {}
    env = dict(os.environ, **launcher)
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=240)
    return r


def install(build, prefix, label):
    """Spack's build and install phases with the recipe's configuration, then the installed
    package as a simulation uses it (install_test.py: ABI checks, both mini-apps, shared and static)."""
    start = time.monotonic()
    b = subprocess.run(["cmake", "--build", str(build)], capture_output=True, text=True)
    check(b.returncode == 0, f"{label}: builds ({time.monotonic() - start:.0f} s)" + ("" if b.returncode == 0 else b.stdout[-3000:]))
    if b.returncode != 0:
        return
    i = subprocess.run(["cmake", "--install", str(build)], capture_output=True, text=True)
    check(i.returncode == 0 and (prefix / "lib" / "cmake" / "scrim" / "scrimConfig.cmake").exists(),
          f"{label}: installs into the prefix" + ("" if i.returncode == 0 else i.stderr[-2000:]))
    cache = (build / "CMakeCache.txt").read_text()
    for name, value in (("SCRIM_WITH_NETCDF", "ON"), ("SCRIM_WITH_HDF5", "ON"), ("SCRIM_NATIVE", "OFF")):
        check(re.search(rf"^{name}:\w+={value}$", cache, re.M) is not None, f"{label}: built with {name}={value}")
    r = subprocess.run(["/usr/bin/python3", str(SOURCE / "tests" / "embed" / "install_test.py"), str(build), str(SOURCE)],
                       capture_output=True, text=True, timeout=900)
    print(r.stdout)
    check(r.returncode == 0, f"{label}: the installed package builds and runs both mini-apps (install_test.py)"
          + ("" if r.returncode == 0 else r.stderr[-3000:]))
    print(f"note: {label}: build, install and mini-apps took {time.monotonic() - start:.0f} s")


tmp = Path(tempfile.mkdtemp(prefix="scrim-spack-"))
try:
    # The representative choice (built and installed with --install), and one with IceT.
    built = dict(netcdf=True)
    choices = [built, dict(hdf5=False, icet=True)]
    # +cuda where nvcc is (scripts/install-cuda-toolkit puts one into .deps/cuda).
    if list(SOURCE.glob(".deps/cuda/nvidia/cu*/bin/nvcc")) or Path("/usr/local/cuda/bin/nvcc").exists() or shutil.which("nvcc"):
        choices.append(dict(cuda=True, cuda_arch=("90",)))
    else:
        print("note: no nvcc here; +cuda is not configured (scripts/install-cuda-toolkit)")
    for choice in choices:
        args = cmake_args(**choice)
        label = " ".join((k + "=" + ",".join(v)) if isinstance(v, tuple) else (("+" if v else "~") + k)
                         for k, v in choice.items()) or "defaults"
        names = [re.match(r"-D(\w+)", a).group(1) for a in args]
        unknown = [n for n in names if n not in known and n not in pending]
        check(not unknown, f"{label}: every option the recipe sets exists in CMakeLists.txt ({unknown or 'all'})")
        build, prefix = tmp / f"build-{len(label)}", tmp / "prefix"
        r = configure(args, build, prefix)
        check(r.returncode == 0, f"{label}: cmake configures with the recipe's arguments "
                                 + ("" if r.returncode == 0 else r.stderr[-2000:]))
        if r.returncode != 0:
            continue
        cache = (build / "CMakeCache.txt").read_text()
        for a in args:
            name, value = re.match(r"-D(\w+):\w+=(.*)", a).groups()
            if name in pending:
                continue
            m = re.search(rf"^{name}:\w+=(.*)$", cache, re.M)
            check(m is not None and m.group(1) == value, f"{label}: {name}={value} in the cache")
        unused = re.findall(r"Manually-specified variables were not used by the project:\s+((?:\s*\w+\n)+)", r.stderr)
        # Of the recipe's (Spack passes its standard ones to every package: CMAKE_VERBOSE_MAKEFILE
        # is unused with Ninja).
        unused_names = (set(unused[0].split()) if unused else set()) & set(names)
        check(unused_names <= pending, f"{label}: CMake uses every argument of the recipe (unused: {sorted(unused_names) or 'none'})")
        if "icet" in choice:
            check("IceT adapter: " in r.stdout and "not found" not in r.stdout.split("IceT adapter:")[1].split("\n")[0],
                  f"{label}: the IceT adapter is configured")
        if INSTALL and choice is built:
            install(build, prefix, label)
finally:
    shutil.rmtree(tmp, ignore_errors=True)

if failures:
    sys.exit(f"spack_recipe_test: {len(failures)} check(s) failed")
print("spack_recipe_test: all checks passed")
