<?xml version="1.0" encoding="UTF-8"?>
<!-- cavsim freeway (see docs/SUMO.md): an entry stretch, the observed 5 km
     segment `main` (x = 0..5000 m), a 100 m `gate` right after it where
     stop-and-go waves are started, and a 1.9 km `exit` stretch. -->
<nodes>
    <node id="n_entry" x="-500.0" y="0.0"/>
    <node id="n_up"    x="0.0"    y="0.0"/>
    <node id="n_down"  x="5000.0" y="0.0"/>
    <node id="n_gate"  x="5100.0" y="0.0"/>
    <node id="n_end"   x="7000.0" y="0.0"/>
</nodes>
