<?xml version="1.0" encoding="UTF-8"?>
<!-- Written from the README's "Scenario files" section only: a kidney-shaped loop
     with a right-hand bend in the middle of its long side. -->
<scenario version="1" name="kidney" backend="highway">
  <description>Kidney: a right-hand bend between two left-hand sweepers.</description>
  <track>
    <segments lanes="2" laneWidth="4">
      <straight length="60"/>
      <arc radius="40" angle="30" turn="right"/>
      <arc radius="40" angle="60" turn="left"/>
      <arc radius="40" angle="30" turn="right"/>
      <straight length="60"/>
      <arc radius="35" angle="180" turn="left"/>
      <straight length="200"/>
      <arc radius="25" angle="90" turn="left"/>
      <straight length="20"/>
      <arc radius="25" angle="90" turn="left"/>
    </segments>
  </track>
  <opponents count="1" minSpeed="6" maxSpeed="8"/>
  <episode maxSteps="1500" learnedLaps="3"/>
</scenario>
