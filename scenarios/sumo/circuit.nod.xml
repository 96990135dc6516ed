<?xml version='1.0' encoding='UTF-8'?>
<!-- Junctions of the circuit (see circuit.edg.xml). -->
<nodes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/nodes_file.xsd">
  <node id="n0" x="0.0" y="0.0" type="priority"/>
  <node id="n1" x="220.0" y="0.0" type="priority"/>
  <node id="n2" x="290.0" y="70.0" type="priority"/>
  <node id="n3" x="290.0" y="160.0" type="priority"/>
  <node id="n4" x="265.0" y="185.0" type="priority"/>
  <node id="n5" x="205.0" y="185.0" type="priority"/>
  <node id="n6" x="176.07455756410573" y="195.528000059646" type="priority"/>
  <node id="n7" x="147.14911512821146" y="206.05600011929198" type="priority"/>
  <node id="n8" x="-14.999884871788538" y="206.056000119292" type="priority"/>
  <node id="n9" x="-34.99988487178854" y="186.056000119292" type="priority"/>
  <node id="n10" x="-34.999884871788566" y="35.000000119292" type="priority"/>
</nodes>