<?xml version="1.0" encoding="UTF-8"?>
<scenario xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
          xsi:noNamespaceSchemaLocation="schema/scenario.xsd"
          version="1" name="paper-track-sumo" backend="sumo">
  <description>The paper-track's segments on the SUMO backend (compiled to plain XML and
    built by netconvert), with two SUMO opponents: the same track on both simulators.</description>
  <track>
    <segments lanes="2" laneWidth="5">
      <straight length="250"/>
      <clothoid length="30" startRadius="INF" endRadius="60" turn="left"/>
      <arc radius="60" angle="61.35211" turn="left"/>
      <clothoid length="30" startRadius="60" endRadius="INF" turn="left"/>
      <straight length="120"/>
      <arc radius="30" angle="90" turn="left"/>
      <straight length="80"/>
      <!-- the S-bend -->
      <arc radius="40" angle="35" turn="right"/>
      <arc radius="40" angle="35" turn="left"/>
      <straight length="196.71"/>
      <arc radius="18" angle="90" turn="left"/>
      <straight length="177.06"/>
      <arc radius="45" angle="90" turn="left"/>
    </segments>
  </track>
  <opponents count="2" minSpeed="8" maxSpeed="12" placement="even"/>
  <ego start="20" lane="0" speed="0"/>
  <episode maxSteps="5000" learnedLaps="10"/>
</scenario>
