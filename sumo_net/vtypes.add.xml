<?xml version="1.0" encoding="UTF-8"?>
<additional>
    <vType id="human" vClass="passenger" color="128,128,128" carFollowModel="Krauss"
           length="5" minGap="2.5" tau="1.0" accel="2.6" decel="4.5" sigma="0.5" speedDev="0.05"/>
    <vType id="cav_inactive" vClass="passenger" color="0,0,0" carFollowModel="Krauss"
           length="5" minGap="2.5" tau="1.0" accel="2.6" decel="4.5" sigma="0.5" speedDev="0.05"/>
    <vType id="cav_probe" vClass="passenger" color="0,160,0" carFollowModel="Krauss"
           length="5" minGap="2.5" tau="1.0" accel="2.6" decel="4.5" sigma="0.5" speedDev="0.05"/>
    <vType id="cav_actuator" vClass="passenger" color="200,0,0" carFollowModel="Krauss"
           length="5" minGap="2.5" tau="1.0" accel="2.6" decel="4.5" sigma="0.5" speedDev="0.05"/>
</additional>
