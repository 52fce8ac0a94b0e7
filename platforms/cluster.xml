<?xml version='1.0'?>
<!DOCTYPE platform SYSTEM "https://simgrid.org/simgrid.dtd">
<!-- A simple commodity cluster for comparison with edison.xml: 4,096 nodes of the same speed on
     one shared backbone (a flat cluster: every message crosses node link, backbone, node link),
     12.5 GB/s (100 Gb/s) node links with 1 µs latency, a 1.6 TB/s backbone with 1 µs latency —
     the bisection of a non-blocking switch fabric, without its topology. -->
<platform version="4.1">
  <zone id="world" routing="Full">
    <cluster id="flat" prefix="node" suffix="" radical="0-4095" speed="460.8Gf" core="1"
             bw="12.5GBps" lat="1us" bb_bw="1600GBps" bb_lat="1us"
             loopback_bw="50GBps" loopback_lat="0.05us"/>
  </zone>
</platform>
