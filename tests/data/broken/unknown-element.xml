<?xml version="1.0" encoding="UTF-8"?>
<scenario version="1" name="extra" backend="highway">
  <track>
    <highwayRoad name="racetrack"/>
  </track>
  <weather rain="heavy"/>
</scenario>
