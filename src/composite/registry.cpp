// The one list of compositors: the CLI, --list-compositors, the tests and the benchmarks all
// enumerate it.
#include "scrim/base/error.hpp"
#include "scrim/composite/compositor.hpp"

namespace scrim::composite {

std::unique_ptr<Compositor> make_serial_direct_send();
std::unique_ptr<Compositor> make_direct_send();
std::unique_ptr<Compositor> make_binary_tree();
std::unique_ptr<Compositor> make_binary_swap();
std::unique_ptr<Compositor> make_radix_k();
std::unique_ptr<Compositor> make_tod_tree();
std::unique_ptr<Compositor> make_dsrb();
std::unique_ptr<Compositor> make_dsrb_tod();
namespace {
std::unique_ptr<Compositor> make_auto_of_all() { return make_auto(make_compositor); }
}  // namespace
#ifdef SCRIM_HAVE_ICET
void add_icet_compositors(std::vector<CompositorInfo>& list);
#endif

const std::vector<CompositorInfo>& registry() {
  static const std::vector<CompositorInfo> all = [] {
    std::vector<CompositorInfo> list = {
      {"serial-direct-send", "every rank sends its rect to the display rank, which blends in order",
       "serial_direct_send.cpp, sec. 2.7", make_serial_direct_send},
      {"direct-send", "P strips; each rank blends one strip from every rank that touches it",
       "direct_send.cpp, sec. 2.7, eq. 4.5", make_direct_send},
      {"binary-tree", "pairs adjacent in visibility order merge whole images, log2 P rounds",
       "binary_tree.cpp, sec. 2.7", make_binary_tree},
      {"binary-swap", "partners swap halves, log2 P rounds; extra ranks folded in first",
       "binary_swap.cpp, sec. 2.7, eq. 4.6", make_binary_swap},
      {"radix-k", "groups of k swap 1/k pieces per round (--radix, default as IceT: k = 8)",
       "radix_k.cpp, sec. 2.7, eq. 4.7", make_radix_k},
      {"tod-tree", "grouped direct send in localities of r, k-ary tree per region, gather (--r, --k)",
       "tod_tree.cpp, ch. 4, Alg. 1-3, eq. 4.1-4.4", make_tod_tree},
      {"dsrb", "a scheduler pairs ready neighbours in per-region depth chains, overlapped with rendering (--regions, --scheduler)",
       "dsrb.cpp, ch. 6, Alg. 4-6", make_dsrb},
      {"dsrb-tod", "DSRB whose ready runs merge by TOD-Tree's grouped direct send (--group)",
       "dsrb.cpp, ch. 7's hybrid; docs/dsrb.md", make_dsrb_tod},
      {"auto", "chooses the compositor, its parameters and the encoding per frame from the cost model, the rects and the render imbalance (--explain)",
       "auto_compositor.cpp, ch. 7's general solution; docs/auto.md", make_auto_of_all},
    };
#ifdef SCRIM_HAVE_ICET
    add_icet_compositors(list);
#endif
    return list;
  }();
  return all;
}

std::unique_ptr<Compositor> make_compositor(const std::string& name) {
  std::string names;
  for (const CompositorInfo& c : registry()) {
    if (c.name == name) return c.make();
    names += (names.empty() ? "" : ", ") + c.name;
  }
  throw Error(cat("unknown compositor '", name, "'; choose one of ", names, " (--list-compositors)"));
}

}  // namespace scrim::composite
