# Spack recipe for scrim (issue 38; README "Spack"). The repository is not published, so build
# from a checkout:
#   spack repo add packaging/spack
#   spack develop --path $PWD scrim@main && spack install scrim@main +hdf5 +icet
# tests/embed/spack_recipe_test.py checks it without Spack: it imports this file with a stub of
# Spack's API and configures scrim with exactly the arguments cmake_args() returns.
from spack.package import *


class Scrim(CMakePackage, CudaPackage):
    """Distributed direct volume renderer and image-compositing library (sort-last, MPI +
    OpenMP), with a C, C++ and Fortran API for rendering a simulation's field in situ."""

    # homepage and git: set them where the repository is published.

    version("main", branch="main")

    variant("mpi", default=True, description="Distribute rendering and compositing over MPI (required)")
    variant("openmp", default=True, description="Render with OpenMP threads inside a rank (required)")
    variant("hdf5", default=True, description="Read HDF5 datasets (parallel HDF5: one hyperslab per rank)")
    variant("netcdf", default=False, description="Read NetCDF time series")
    variant("icet", default=False, description="Build the IceT adapter (compositors icet:*)")
    variant("python", default=False, description="Build the Python module (import scrim)")
    # cuda and cuda_arch come from CudaPackage: the CUDA blend kernels and device compositing.

    # scrim's communicator, compositors and ray caster are MPI and OpenMP code throughout.
    conflicts("~mpi", msg="scrim has no build without MPI: every render is distributed over a communicator")
    conflicts("~openmp", msg="scrim has no build without OpenMP: the ray caster threads with it")

    depends_on("cmake@3.25:", type="build")
    depends_on("ninja", type="build")
    depends_on("mpi")
    depends_on("libpng")
    depends_on("zlib-api")
    depends_on("nlohmann-json@3.10:")
    depends_on("cli11")
    depends_on("lz4")
    depends_on("zstd")
    depends_on("hdf5+mpi", when="+hdf5")
    depends_on("netcdf-c+mpi", when="+netcdf")
    depends_on("icet", when="+icet")
    depends_on("python@3.9:", when="+python")
    depends_on("py-pybind11@2.10:", when="+python", type="build")
    depends_on("py-numpy", when="+python", type=("build", "run"))

    generator("ninja")

    def cmake_args(self):
        spec = self.spec

        def on_off(name):
            return "ON" if spec.satisfies("+" + name) else "OFF"

        args = [
            # Spack's compiler wrappers give the target's flags; -march=native would tie the
            # binary to the build machine.
            self.define("SCRIM_NATIVE", False),
            self.define("SCRIM_BUILD_TESTS", self.run_tests),
            self.define("SCRIM_BUILD_BENCH", False),
            self.define_from_variant("SCRIM_BUILD_PYTHON", "python"),
            # ON or OFF, never AUTO: a variant decides, not what the build machine happens to have.
            self.define("SCRIM_WITH_HDF5", on_off("hdf5")),
            self.define("SCRIM_WITH_NETCDF", on_off("netcdf")),
            self.define("SCRIM_WITH_ICET", on_off("icet")),
            # The drop-in IceT libraries replace ParaView's: not for a Spack prefix.
            self.define("SCRIM_WITH_ICET_DROPIN", "OFF"),
            self.define_from_variant("SCRIM_WITH_CUDA", "cuda"),
        ]
        if spec.satisfies("+cuda"):
            archs = spec.variants["cuda_arch"].value
            if archs and "none" not in archs:
                args.append(self.define("SCRIM_CUDA_ARCHITECTURES", ";".join(archs)))
        return args
