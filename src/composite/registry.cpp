// The one list of compositors: the CLI, --list-compositors, the tests and the benchmarks all
// enumerate it.
#include "scrim/base/error.hpp"
#include "scrim/composite/compositor.hpp"
#include "scrim/composite/tod_tree_plan.hpp"

namespace scrim::composite {

std::unique_ptr<Compositor> make_serial_direct_send();
std::unique_ptr<Compositor> make_direct_send();
std::unique_ptr<Compositor> make_binary_tree();
std::unique_ptr<Compositor> make_binary_swap();
std::unique_ptr<Compositor> make_radix_k();
std::unique_ptr<Compositor> make_tod_tree();
std::unique_ptr<Compositor> make_dsrb();
std::unique_ptr<Compositor> make_dsrb_tod();
model::Estimate direct_send_estimate(const CostQuery&);
model::Estimate binary_swap_estimate(const CostQuery&);
model::Estimate radix_k_estimate(const CostQuery&);
namespace {
std::unique_ptr<Compositor> make_auto_of_all() { return make_auto(make_compositor); }
}  // namespace
#ifdef SCRIM_HAVE_ICET
void add_icet_compositors(std::vector<CompositorInfo>& list);
#endif

const std::vector<CompositorInfo>& registry() {
  static const std::vector<CompositorInfo> all = [] {
    const std::vector<std::string> rounds = {"round1", "round2", "gather"};
    const std::vector<std::string> dsrb = {"start", "merge", "scheduler", "gather"};
    std::vector<CompositorInfo> list = {
      {.name = "serial-direct-send", .description = "every rank sends its rect to the display rank, which blends in order",
       .source = "serial_direct_send.cpp, sec. 2.7", .make = make_serial_direct_send, .fault_points = {"round1"}},
      {.name = "direct-send", .description = "P strips; each rank blends one strip from every rank that touches it",
       .source = "direct_send.cpp, sec. 2.7, eq. 4.5", .make = make_direct_send, .estimate = direct_send_estimate,
       .fault_points = {"round1", "gather"}},
      {.name = "binary-tree", .description = "pairs adjacent in visibility order merge whole images, log2 P rounds",
       .source = "binary_tree.cpp, sec. 2.7", .make = make_binary_tree, .fault_points = rounds},
      {.name = "binary-swap", .description = "partners swap halves, log2 P rounds; extra ranks folded in first",
       .source = "binary_swap.cpp, sec. 2.7, eq. 4.6", .make = make_binary_swap, .estimate = binary_swap_estimate,
       .fault_points = rounds},
      {.name = "radix-k", .description = "groups of k swap 1/k pieces per round (--radix, default as IceT: k = 8)",
       .source = "radix_k.cpp, sec. 2.7, eq. 4.7", .make = make_radix_k, .estimate = radix_k_estimate, .fault_points = rounds},
      {.name = "tod-tree", .description = "grouped direct send in localities of r, k-ary tree per region, gather (--r, --k)",
       .source = "tod_tree.cpp, ch. 4, Alg. 1-3, eq. 4.1-4.4", .make = make_tod_tree, .estimate = tod_tree_estimate,
       .fault_points = rounds, .on_device = true},
      {.name = "dsrb", .description = "a scheduler pairs ready neighbours in per-region depth chains, overlapped with rendering (--regions, --scheduler)",
       .source = "dsrb.cpp, ch. 6, Alg. 4-6", .make = make_dsrb, .fault_points = dsrb},
      {.name = "dsrb-tod", .description = "DSRB whose ready runs merge by TOD-Tree's grouped direct send (--group)",
       .source = "dsrb_tod.cpp, ch. 7's hybrid; docs/dsrb.md", .make = make_dsrb_tod, .fault_points = dsrb},
      {.name = "auto", .description = "chooses the compositor, its parameters and the encoding per frame from the cost model, the rects and the render imbalance (--explain)",
       .source = "auto_compositor.cpp, ch. 7's general solution; docs/auto.md", .make = make_auto_of_all,
       .fault_points = {"round1", "gather"}},
    };
#ifdef SCRIM_HAVE_ICET
    add_icet_compositors(list);
#endif
    return list;
  }();
  return all;
}

const CompositorInfo& compositor_info(const std::string& name) {
  std::string names;
  for (const CompositorInfo& c : registry()) {
    if (c.name == name) return c;
    names += (names.empty() ? "" : ", ") + c.name;
  }
  throw Error(cat("unknown compositor '", name, "'; choose one of ", names, " (--list-compositors)"));
}

std::unique_ptr<Compositor> make_compositor(const std::string& name) { return compositor_info(name).make(); }

}  // namespace scrim::composite
