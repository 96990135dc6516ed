<?xml version="1.0" encoding="UTF-8"?>
<scenario version="1" name="mixed" backend="highway">
  <track>
    <sumo nodes="not-xml.xml" edges="truncated.xml" loop="e1"/>
  </track>
</scenario>
