<?xml version="1.0" encoding="UTF-8"?>
<!-- An oval for the SUMO backend: plain XML, built by netconvert (never edit the .net.xml). -->
<nodes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/nodes_file.xsd">
    <node id="south_w" x="0.0" y="0.0" type="priority"/>
    <node id="south_e" x="150.0" y="0.0" type="priority"/>
    <node id="north_e" x="150.0" y="70.0" type="priority"/>
    <node id="north_w" x="0.0" y="70.0" type="priority"/>
</nodes>
