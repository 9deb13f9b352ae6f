<?xml version="1.0" encoding="UTF-8"?>
<!-- Two lanes everywhere, 100 km/h (27.78 m/s); lane 0 is the right lane.
     `main` is the observed segment.  A wave lowers the speed limit of
     `gate` for its spill-back time: the jam forms at x = 5000 m and grows
     upstream into `main`, as in the CTM.  `exit` gives the vehicles that
     leave the jam room to accelerate before the network ends. -->
<edges>
    <edge id="entry" from="n_entry" to="n_up"   numLanes="2" speed="27.78"/>
    <edge id="main"  from="n_up"    to="n_down" numLanes="2" speed="27.78"/>
    <edge id="gate"  from="n_down"  to="n_gate" numLanes="2" speed="27.78"/>
    <edge id="exit"  from="n_gate"  to="n_end"  numLanes="2" speed="27.78"/>
</edges>
