<?xml version="1.0" encoding="UTF-8"?>
<scenario version="1" name="beams" backend="highway">
  <track>
    <highwayRoad name="racetrack"/>
  </track>
  <ego start="10"/>
  <sensors noisy="false"
           beams="-90 -60 -30 0 30 60 90"/>
</scenario>
