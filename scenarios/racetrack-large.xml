<?xml version="1.0" encoding="UTF-8"?>
<scenario xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
          xsi:noNamespaceSchemaLocation="schema/scenario.xsd"
          version="1" name="racetrack-large" backend="highway">
  <description>highway-env's racetrack-large-v0: three lanes, about 580 m a lap; three IDM opponents.</description>
  <track>
    <highwayRoad name="racetrack-large"/>
  </track>
  <opponents count="3" minSpeed="6" maxSpeed="9"/>
  <ego start="20" lane="1" speed="0"/>
  <episode maxSteps="3000" learnedLaps="10"/>
</scenario>
