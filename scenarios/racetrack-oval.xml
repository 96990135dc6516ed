<?xml version="1.0" encoding="UTF-8"?>
<scenario xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
          xsi:noNamespaceSchemaLocation="schema/scenario.xsd"
          version="1" name="racetrack-oval" backend="highway">
  <description>highway-env's racetrack-oval-v0 with three lanes: long straights, 20 m half circles; two IDM opponents.</description>
  <track>
    <highwayRoad name="racetrack-oval" lanes="3"/>
  </track>
  <opponents count="2" minSpeed="6" maxSpeed="9"/>
  <ego start="20" lane="1" speed="0"/>
  <episode maxSteps="3000" learnedLaps="10"/>
</scenario>
