<?xml version="1.0" encoding="UTF-8"?>
<net version="1.20">
  <edge id="e1"/>
</net>
