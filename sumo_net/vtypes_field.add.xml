<?xml version="1.0" encoding="UTF-8"?>
<!-- cavsim vehicle types of scenarios/field.ini (sumo_drivers = field;
     docs/SUMO.md, "field.ini"): drivers whose own errors and reaction time
     make stop-and-go waves at a bottleneck, with no gate.
     Humans drive the Extended IDM (Salles, Kaufmann and Reuss 2020), with its
     estimation and driving errors at SUMO's defaults, and
       length + minGap = 8 m      -> a standing jam of ~218 veh/km on two lanes
                                     (109 a lane; cavsim calibrate)
       tau = 1.2 s                -> a saturated road carries ~4030 veh/h on two lanes
       accel = decel = 1.5 m/s^2  -> gentle drivers: a queue amplifies what it gets
       treaction = 1.5 s          -> acceleration updated every 1.8 s at SUMO's
                                     0.6-s step (whole steps): unstable enough that
                                     waves stop vehicles, not so that free flow breaks
       taccmax 0.6 s, Mbegin 0.3  -> a prompt drive-off: jam heads at -16.7 km/h,
                                     discharge ~3400 veh/h (capacity drop ~16 %)
       speedDev = 0.05            -> desired speeds 100 km/h +- 5 %
     CAVs drive the IDM with the same numbers and no error, reaction time or
     drive-off term: they are automated.  They must not drive EIDM: EIDM adds
     its reaction time to the startup delay, and SUMO 1.15 fails the assertion
     veh->getSpeed() <= SUMO_const_haltingSpeed in MSCFModel::applyStartupDelay
     when a TraCI-commanded vehicle (an actuator's setSpeed) starts within it,
     which aborts the whole process under libsumo (seen in cavsim calibrate).
     Calibrated at SUMO's step 0.6 s (the default sumo-step): treaction acts
     in whole steps, so another step changes the drivers.
     Fuel and CO2: HBEFA3/PC_G_EU4, as vtypes.add.xml.  Colours as there. -->
<additional>
    <vType id="human" vClass="passenger" emissionClass="HBEFA3/PC_G_EU4" color="128,128,128" carFollowModel="EIDM"
           length="5" minGap="3" tau="1.2" accel="1.5" decel="1.5" speedDev="0.05"
           treaction="1.5" taccmax="0.6" Mbegin="0.3"/>
    <vType id="cav_inactive" vClass="passenger" emissionClass="HBEFA3/PC_G_EU4" color="0,0,0" carFollowModel="IDM"
           length="5" minGap="3" tau="1.2" accel="1.5" decel="1.5" speedDev="0.05" startupDelay="0"/>
    <vType id="cav_probe" vClass="passenger" emissionClass="HBEFA3/PC_G_EU4" color="0,160,0" carFollowModel="IDM"
           length="5" minGap="3" tau="1.2" accel="1.5" decel="1.5" speedDev="0.05" startupDelay="0"/>
    <vType id="cav_actuator" vClass="passenger" emissionClass="HBEFA3/PC_G_EU4" color="200,0,0" carFollowModel="IDM"
           length="5" minGap="3" tau="1.2" accel="1.5" decel="1.5" speedDev="0.05" startupDelay="0"/>
</additional>
