<?xml version="1.0" encoding="UTF-8"?>
<!-- Two lanes everywhere, 100 km/h (27.78 m/s).  Lane 0 is the right lane.
     `main` is the observed segment (x = 0..5000 m); `gate` is the 100 m
     stretch whose speed limit is lowered to start a wave. -->
<edges>
    <edge id="entry" from="n_entry" to="n_up"    numLanes="2" speed="27.78"/>
    <edge id="main"  from="n_up"    to="n_down"  numLanes="2" speed="27.78"/>
    <edge id="exit"  from="n_down"  to="n_gate"  numLanes="2" speed="27.78"/>
    <edge id="gate"  from="n_gate"  to="n_gate2" numLanes="2" speed="27.78"/>
    <edge id="sink"  from="n_gate2" to="n_sink"  numLanes="2" speed="27.78"/>
</edges>
