<?xml version="1.0" encoding="UTF-8"?>
<scenario version="1" name="bad-attr" backend="sumo">
  <track>
    <sumo nodes="square.nod.xml" edges="bad-attr.edg.xml" loop="a b c d"/>
  </track>
</scenario>
