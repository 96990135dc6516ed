<?xml version="1.0" encoding="UTF-8"?>
<scenario xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
          xsi:noNamespaceSchemaLocation="schema/scenario.xsd"
          version="1" name="racetrack" backend="highway">
  <description>highway-env's racetrack (racetrack-v0): two lanes, about 360 m a lap,
    curves of 15 to 25 m radius; one IDM opponent.</description>
  <track>
    <highwayRoad name="racetrack"/>
  </track>
  <opponents count="1" minSpeed="6" maxSpeed="9"/>
  <ego start="20" lane="0" speed="0"/>
  <vehicle grip="1.0"/>
  <episode maxSteps="3000" simulationFrequency="15" policyFrequency="5" learnedLaps="10"/>
</scenario>
