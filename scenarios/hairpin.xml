<?xml version="1.0" encoding="UTF-8"?>
<scenario xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
          xsi:noNamespaceSchemaLocation="schema/scenario.xsd"
          version="1" name="hairpin" backend="highway">
  <description>A 150 m straight into a 12 m hairpin, an S-bend and a 24.5 m U-turn:
    424 m a lap on an 8 m road, where braking before the hairpin is the whole task.</description>
  <track>
    <segments lanes="2" laneWidth="4">
      <straight length="150"/>
      <arc radius="12" angle="180" turn="left"/>
      <straight length="60"/>
      <arc radius="25" angle="60" turn="right"/>
      <arc radius="25" angle="60" turn="left"/>
      <straight length="46.69873"/>
      <arc radius="24.5" angle="180" turn="left"/>
    </segments>
  </track>
  <opponents count="0"/>
  <ego start="10" lane="0" speed="0"/>
  <episode maxSteps="3000" learnedLaps="10"/>
</scenario>
