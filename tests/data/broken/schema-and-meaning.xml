<?xml version="1.0" encoding="UTF-8"?>
<scenario version="1" name="both" backend="highway">
  <track>
    <segments lanes="2" laneWidth="4">
      <straight length="100"/>
      <arc radius="30" angle="180" turn="left"/>
      <straight length="90"/>
      <arc radius="30" angle="175" turn="left"/>
    </segments>
  </track>
  <weather rain="heavy"/>
</scenario>
