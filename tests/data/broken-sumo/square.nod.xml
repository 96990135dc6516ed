<?xml version="1.0" encoding="UTF-8"?>
<nodes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/nodes_file.xsd">
    <node id="sw" x="0" y="0"/>
    <node id="se" x="100" y="0"/>
    <node id="ne" x="100" y="100"/>
    <node id="nw" x="0" y="100"/>
</nodes>
