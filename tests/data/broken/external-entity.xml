<?xml version="1.0"?>
<!DOCTYPE scenario [ <!ENTITY secret SYSTEM "file:///etc/passwd"> ]>
<scenario version="1" name="xxe" backend="highway"><description>&secret;</description>
  <track><highwayRoad name="racetrack"/></track>
</scenario>
