<?xml version="1.0" encoding="UTF-8"?>
<scenario version="1" name="features" backend="highway">
  <track>
    <highwayRoad name="racetrack"/>
  </track>
  <ego start="400"/>
  <sensors features="pixels"/>
</scenario>
