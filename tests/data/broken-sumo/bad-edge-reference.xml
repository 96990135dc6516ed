<?xml version="1.0" encoding="UTF-8"?>
<scenario version="1" name="bad-ref" backend="sumo">
  <track>
    <sumo nodes="square.nod.xml" edges="bad-ref.edg.xml" loop="a b c d"/>
  </track>
</scenario>
