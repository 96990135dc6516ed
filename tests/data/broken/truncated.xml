<?xml version="1.0" encoding="UTF-8"?>
<scenario version="1" name="cut" backend="highway">
  <track>
    <highwayRoad name="racetrack"/>
