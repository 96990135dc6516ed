<?xml version="1.0" encoding="UTF-8"?>
<scenario version="1" name="segments" backend="highway">
  <track>
    <segments>
      <straight length="0"/>
      <arc radius="50" angle="400" turn="up"/>
    </segments>
  </track>
</scenario>
