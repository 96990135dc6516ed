<?xml version="1.0" encoding="UTF-8"?>
<scenario xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
          xsi:noNamespaceSchemaLocation="schema/scenario.xsd"
          version="1" name="sumo-oval" backend="sumo">
  <description>A SUMO oval from plain XML (sumo/oval.nod.xml, sumo/oval.edg.xml): two
    150 m straights and 35 m half circles, two 3.5 m lanes, five SUMO opponents.</description>
  <track>
    <sumo nodes="sumo/oval.nod.xml" edges="sumo/oval.edg.xml" loop="south east north west"/>
  </track>
  <opponents count="5" minSpeed="8" maxSpeed="12" placement="even"/>
  <ego start="10" lane="0" speed="0"/>
  <episode maxSteps="3000" learnedLaps="10"/>
</scenario>
