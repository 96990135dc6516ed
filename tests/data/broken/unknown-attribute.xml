<?xml version="1.0" encoding="UTF-8"?>
<scenario version="1" name="typo" backend="highway">
  <track>
    <highwayRoad name="racetrack"/>
  </track>
  <opponents count="1" minSpeed="6" maxSpeeed="9"/>
</scenario>
