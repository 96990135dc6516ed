<?xml version="1.0" encoding="UTF-8"?>
<edges xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/edges_file.xsd">
    <edge id="a" from="sw" to="se" numLanes="1" width="4"/>
    <edge id="b" from="se" to="ne" numLanes="1" width="4"/>
    <edge id="c" from="ne" to="nowhere" numLanes="1" width="4"/>
    <edge id="d" from="nw" to="sw" numLanes="1" width="4"/>
</edges>
