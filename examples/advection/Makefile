# A Fortran simulation built with make against an installed scrim, through pkg-config:
#   make -C examples/advection PKG_CONFIG_PATH=/scrim/prefix/lib/pkgconfig [BUILD=dir] [STATIC=1]
#   mpirun -np 3 examples/advection/advection 40 40 20 advection.mp4 -
# STATIC=1 links libscrim_fortran.a and libscrim.a (the program needs no libscrim.so) with what
# `pkg-config --static` lists for them.
MPIFC ?= mpifort
BUILD ?= .
comma := ,
SCRIM_FFLAGS := $(shell pkg-config --cflags scrim-fortran)
ifeq ($(STATIC),1)
SCRIM_LIBDIR := $(shell pkg-config --variable=libdir scrim)
SCRIM_LIBS := $(SCRIM_LIBDIR)/libscrim_fortran.a $(SCRIM_LIBDIR)/libscrim.a \
              $(filter-out -lscrim -lscrim_fortran,$(shell pkg-config --static --libs scrim-fortran))
else
SCRIM_LIBS := $(shell pkg-config --libs scrim-fortran)
endif
# The library's folder for the loader (or set LD_LIBRARY_PATH, or install into a system prefix).
SCRIM_RPATH := $(patsubst -L%,-Wl$(comma)-rpath$(comma)%,$(filter -L%,$(SCRIM_LIBS)))

$(BUILD)/advection: advection.f90
	$(MPIFC) -O2 $(SCRIM_FFLAGS) -J $(BUILD) -o $@ $< $(SCRIM_LIBS) $(SCRIM_RPATH)

clean:
	rm -f $(BUILD)/advection $(BUILD)/*.mod
.PHONY: clean
