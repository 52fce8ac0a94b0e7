<?xml version='1.0'?>
<!DOCTYPE platform SYSTEM "https://simgrid.org/simgrid.dtd">
<!-- An Edison-like machine (NERSC's Cray XC30, the dissertation's machine, ch. 4-6) for SimGrid
     SMPI. Assumptions, from the public descriptions of Edison and of Cray's Aries network:
     - Aries dragonfly: 4 nodes per router (one blade), 16 routers per chassis all-to-all (1 link
       each pair), 6 chassis per group (two cabinets) all-to-all (3 links each pair), groups
       all-to-all (10 links each pair): SimGrid's DRAGONFLY "15,10;6,3;16,1;4" = 15 groups × 6 ×
       16 × 4 = 5,760 nodes (Edison had 5,586 compute nodes; SimGrid allows at most 16 groups
       here, one per router of a chassis).
     - 8 GiB/s (8.59 GB/s) of MPI bandwidth per link and node injection: the "about 8GB/s" of
       NERSC's page read as the dissertation reads it, whose β = 1.86e-9 s per 16-byte pixel is
       8.6 GB/s (eq. 4.4's β and this file's links agree). Until 2026-12-15 this file had 8 GB/s
       (8e9 B/s); the `link_bw` column of the CSV files in bench/results/ says which rows were simulated with it.
     - 0.25 µs per hop: a neighbour on the same router is 2 hops (0.5 µs), the far side of the
       machine 5-7 hops (1.3-1.8 µs); with the software overhead SMPI adds per message this spans
       the 0.25-3.7 µs measured on Edison.
     - 460.8 Gflop/s per node (2 × 12-core Ivy Bridge at 2.4 GHz): the speed simulated
       computation (blending, rendering delays) runs at.
     - Shortest-path routing (SimGrid has no adaptive routing): some patterns contend on single
       links where Aries would spread them; one rank per node. -->
<platform version="4.1">
  <zone id="world" routing="Full">
    <cluster id="edison" prefix="nid" suffix="" radical="0-5759" speed="460.8Gf" core="1"
             bw="8GiBps" lat="0.25us" loopback_bw="50GBps" loopback_lat="0.05us"
             topology="DRAGONFLY" topo_parameters="15,10;6,3;16,1;4"/>
  </zone>
</platform>
