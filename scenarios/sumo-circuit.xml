<?xml version="1.0" encoding="UTF-8"?>
<scenario xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
          xsi:noNamespaceSchemaLocation="schema/scenario.xsd"
          version="1" name="sumo-circuit" backend="sumo">
  <description>A 982 m SUMO circuit from plain XML (sumo/circuit.*.xml): curves of 20 to
    70 m radius, an S-bend, three 3.5 m lanes and twelve SUMO opponents.</description>
  <track>
    <sumo nodes="sumo/circuit.nod.xml" edges="sumo/circuit.edg.xml"
          loop="e0 e1 e2 e3 e4 e5 e6 e7 e8 e9 e10"/>
  </track>
  <opponents count="12" minSpeed="8" maxSpeed="14" placement="even"/>
  <ego start="10" lane="1" speed="0"/>
  <episode maxSteps="4000" learnedLaps="10"/>
</scenario>
