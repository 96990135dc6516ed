<?xml version="1.0" encoding="UTF-8"?>
<scenario version="1" name="sumo-lane" backend="sumo">
  <track>
    <sumo nodes="../../../scenarios/sumo/oval.nod.xml" edges="../../../scenarios/sumo/oval.edg.xml" loop="south east north west"/>
  </track>
  <ego start="10" lane="2"/>
</scenario>
