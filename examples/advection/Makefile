# A Fortran simulation built with make against an installed scrim, through pkg-config:
#   make -C examples/advection PKG_CONFIG_PATH=/scrim/prefix/lib/pkgconfig [BUILD=dir]
#   mpirun -np 3 examples/advection/advection 40 40 20 frames 0
MPIFC ?= mpifort
BUILD ?= .
comma := ,
SCRIM_FFLAGS := $(shell pkg-config --cflags scrim-fortran)
SCRIM_LIBS := $(shell pkg-config --libs scrim-fortran)
# The library's folder for the loader (or set LD_LIBRARY_PATH, or install into a system prefix).
SCRIM_RPATH := $(patsubst -L%,-Wl$(comma)-rpath$(comma)%,$(filter -L%,$(SCRIM_LIBS)))

$(BUILD)/advection: advection.f90
	$(MPIFC) -O2 $(SCRIM_FFLAGS) -J $(BUILD) -o $@ $< $(SCRIM_LIBS) $(SCRIM_RPATH)

clean:
	rm -f $(BUILD)/advection $(BUILD)/*.mod
.PHONY: clean
