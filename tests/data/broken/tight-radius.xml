<?xml version="1.0" encoding="UTF-8"?>
<scenario version="1" name="tight" backend="highway">
  <track>
    <segments lanes="3" laneWidth="4">
      <straight length="50"/>
      <arc radius="7" angle="180" turn="left"/>
      <straight length="50"/>
      <arc radius="7" angle="180" turn="left"/>
    </segments>
  </track>
</scenario>
