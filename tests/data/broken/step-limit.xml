<?xml version="1.0" encoding="UTF-8"?>
<scenario version="1" name="short" backend="highway">
  <track>
    <highwayRoad name="racetrack-large"/>
  </track>
  <episode maxSteps="200" learnedLaps="10"/>
</scenario>
