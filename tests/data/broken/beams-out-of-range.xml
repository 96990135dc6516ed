<?xml version="1.0" encoding="UTF-8"?>
<scenario version="1" name="beams" backend="highway">
  <track>
    <highwayRoad name="racetrack"/>
  </track>
  <sensors beams="-90 -80 -70 -60 -50 -40 -30 -20 -10 0 10 20 30 40 50 60 70 80 200"/>
</scenario>
