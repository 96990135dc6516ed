<?xml version="1.0" encoding="UTF-8"?>
<scenario xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
          xsi:noNamespaceSchemaLocation="schema/scenario.xsd"
          version="1" name="lane-keeping" backend="highway">
  <description>A closed lane-keeping loop from highway-env lane classes: two wavy
    (sine) straights of 200 m joined by 40 m half circles, two 4 m lanes; no opponents.</description>
  <track>
    <highwayRoad name="lane-keeping" lanes="2"/>
  </track>
  <opponents count="0"/>
  <ego start="0" lane="0" speed="0"/>
  <episode maxSteps="3000" learnedLaps="10"/>
</scenario>
