<?xml version="1.0" encoding="UTF-8"?>
<!-- cavsim vehicle types (docs/SUMO.md, "Calibration").
     All four types drive alike (colour apart), except that the CAVs start
     without delay (automated; and SUMO 1.15 fails an assertion in
     MSCFModel::applyStartupDelay for TraCI-controlled vehicles that have a
     startupDelay, aborting the process).  Krauss car following, calibrated
     to the paper's CTM:
       length + minGap = 16.67 m  -> jam density 2 lanes / 16.67 m = 120 veh/km (P)
       tau = 1.0 s                -> free-flow capacity ~4000 veh/h on two lanes
       startupDelay = 1.5 s       -> a human that had to stop starts 1.5 s late:
                                     discharge from a jam ~2950 veh/h (capacity
                                     drop ~26 %, alpha ~0.26) and jam heads that
                                     travel upstream at -33 km/h (lambda_d)
       speedDev = 0.05            -> desired speeds 100 km/h +- 5 %
     Fuel and CO2 (cavsim's fuel_kg, co2_kg; SUMO's emission outputs) come
     from SUMO's HBEFA3 model for a petrol passenger car, Euro 4
     (HBEFA3/PC_G_EU4, SUMO's default class for passenger cars, stated
     here so that it is plain); every type has the same class.
     Colours: human grey, inactive CAV black, probe green, actuator red; while
     a CAV senses or is controlled the plant recolours it (yellow: triggered
     inactive CAV, bright green: sensing probe, orange: sensing actuator,
     magenta: controlled actuator). -->
<additional>
    <vType id="human" vClass="passenger" emissionClass="HBEFA3/PC_G_EU4" color="128,128,128" carFollowModel="Krauss"
           length="5" minGap="11.67" tau="1.0" accel="2.6" decel="4.5" sigma="0.5"
           speedDev="0.05" startupDelay="1.5"/>
    <vType id="cav_inactive" vClass="passenger" emissionClass="HBEFA3/PC_G_EU4" color="0,0,0" carFollowModel="Krauss"
           length="5" minGap="11.67" tau="1.0" accel="2.6" decel="4.5" sigma="0.5"
           speedDev="0.05" startupDelay="0"/>
    <vType id="cav_probe" vClass="passenger" emissionClass="HBEFA3/PC_G_EU4" color="0,160,0" carFollowModel="Krauss"
           length="5" minGap="11.67" tau="1.0" accel="2.6" decel="4.5" sigma="0.5"
           speedDev="0.05" startupDelay="0"/>
    <vType id="cav_actuator" vClass="passenger" emissionClass="HBEFA3/PC_G_EU4" color="200,0,0" carFollowModel="Krauss"
           length="5" minGap="11.67" tau="1.0" accel="2.6" decel="4.5" sigma="0.5"
           speedDev="0.05" startupDelay="0"/>
</additional>
