<?xml version="1.0" encoding="UTF-8"?>
<scenario version="1" name="lanes" backend="highway">
  <track>
    <highwayRoad name="racetrack" lanes="4"/>
  </track>
  <opponents count="2" minSpeed="9" maxSpeed="6"/>
  <ego lane="3"/>
  <episode simulationFrequency="15" policyFrequency="4"/>
</scenario>
