<?xml version="1.0" encoding="UTF-8"?>
<scenario version="2" name="Bad Name" backend="carla">
  <track>
    <highwayRoad name="racetrack"/>
  </track>
  <episode maxSteps="-5"/>
</scenario>
