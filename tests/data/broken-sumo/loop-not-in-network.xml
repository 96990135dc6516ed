<?xml version="1.0" encoding="UTF-8"?>
<scenario version="1" name="bad-loop" backend="sumo">
  <track>
    <sumo nodes="square.nod.xml" edges="square.edg.xml" loop="a b nowhere d"/>
  </track>
</scenario>
