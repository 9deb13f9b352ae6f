<?xml version="1.0" encoding="UTF-8"?>
<!-- cavsim freeway: entry stretch, the observed 5 km segment `main`, and an
     exit stretch where stop-and-go waves are started (see docs/SUMO.md). -->
<nodes>
    <node id="n_entry" x="-500.0" y="0.0"/>
    <node id="n_up"    x="0.0"    y="0.0"/>
    <node id="n_down"  x="5000.0" y="0.0"/>
    <node id="n_gate"  x="6000.0" y="0.0"/>
    <node id="n_gate2" x="6100.0" y="0.0"/>
    <node id="n_sink"  x="7000.0" y="0.0"/>
</nodes>
