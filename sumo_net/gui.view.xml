<?xml version="1.0" encoding="UTF-8"?>
<!-- sumo-gui view of a cavsim run (cavsim run ... with the gui option; make copies it beside the
     network).  The road is 7 km long and 6.4 m wide, so lanes and vehicles
     are drawn exaggerated: a lane 3x as wide, a vehicle 4x as large
     (20 m x 7.2 m; a vehicle takes 16.7 m in a jam, so a jam is a bar),
     boxes coloured as the plant colours them (docs/SUMO.md:
     humans grey, inactive CAVs black, probes green, actuators red;
     triggered yellow, sensing bright green / orange, controlled magenta).
     The viewport frames x = 2.5 .. 5.1 km of the 5 km road, where the
     waves entering at x = 5 km meet the actuators coming from upstream;
     cavsim sets the same frame by TraCI for any road length (the second
     half of the segment and the gate). -->
<viewsettings>
    <scheme name="cavsim">
        <opengl antialiase="1" dither="0"/>
        <background backgroundColor="255,255,255" showGrid="0" gridXSize="100.00" gridYSize="100.00"/>
        <edges laneEdgeMode="0" laneShowBorders="1" showLinkDecals="0" showRails="0"
               hideConnectors="1" widthExaggeration="3" minSize="0" showDirection="0">
            <colorScheme name="uniform">
                <entry color="200,200,200" name="road"/>
            </colorScheme>
        </edges>
        <vehicles vehicleMode="0" vehicleQuality="1" vehicle_minSize="1.00"
                  vehicle_exaggeration="4.00" vehicle_constantSize="0" showBlinker="0"
                  drawMinGap="0" showBTRange="0">
            <colorScheme name="given vehicle/type/route color">
                <entry color="128,128,128"/>
            </colorScheme>
        </vehicles>
        <junctions junctionMode="0" drawShape="0">
            <colorScheme name="uniform">
                <entry color="200,200,200"/>
            </colorScheme>
        </junctions>
    </scheme>
    <viewport zoom="400" x="3800.00" y="-3.20" angle="0.00"/>
    <delay value="0"/>
</viewsettings>
