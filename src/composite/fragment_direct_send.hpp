// Fragments that are not contiguous in the order, composited in one round (composite-internal;
// fragments.hpp says when compose_fragments takes this path).
//
// Direct send over fragments: the screen area the fragments cover is cut into S ≤ P row strips
// (as the compositors balance theirs), rank v < S owns strip v; S is the count of P, P/2, …, 1
// that the cost model (options.machine) prices lowest, since every run's part in a strip is a
// message of its own (at thousands of ranks, P strips would be a row each). Every rank sends the part
// of each of its runs inside each strip to the strip's owner (through the wire: dense, sparse,
// compressed as --encoding and --compress say; an empty part is not sent), and each owner blends
// what it gets in the global order of the runs, whatever order it arrives in. The display rank
// then gathers the strips and blends the background. Every rank knows every run's rect (one
// all-reduce of one word a run), so every receiver knows what each message holds.
//
// Exact for any interleaving: every pixel of the image is blended by one rank, front to back,
// from every run that covers it. Against the passes (each a whole compose() over every rank,
// then the display's blend of the passes' images) it costs one exchange and one gather whatever
// the number of passes, but every message carries one run's piece, so a rank sends up to
// runs × S messages where a compositor sends a few per round.
#pragma once

#include <vector>

#include "scrim/composite/fragments.hpp"

namespace scrim::composite {

// Collective. `run_owners`: the rank of every run of the global order, front to back (no two
// consecutive alike); `mine`: this rank's runs in that order, each with its rect. The final image
// on frame.display_rank (background blended), an empty one elsewhere. Throws the same Error on
// every rank for a bad context (make_context's checks).
image::Image compose_runs_direct(const comm::Communicator& comm, const std::vector<int>& run_owners,
                                 const std::vector<image::Image>& mine, const FragmentFrame& frame, Stats& stats);

}  // namespace scrim::composite
