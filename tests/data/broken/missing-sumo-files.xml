<?xml version="1.0" encoding="UTF-8"?>
<scenario version="1" name="sumo-missing" backend="sumo">
  <track>
    <sumo nodes="nowhere.nod.xml" edges="nowhere.edg.xml" loop="e1 e2"/>
  </track>
</scenario>
