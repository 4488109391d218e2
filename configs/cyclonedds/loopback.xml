<?xml version="1.0" encoding="UTF-8"?>
<!-- ffmpc's Cyclone DDS configuration for one host: DDS uses the loopback interface only, never
     multicast, and discovers its peers by unicast to 127.0.0.1. Every test, benchmark and
     default config uses it, through CYCLONEDDS_URI=file://<repo>/configs/cyclonedds/loopback.xml
     or transport.cyclone_config. See docs/dds.md. -->
<CycloneDDS xmlns="https://cdds.io/config"
            xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:schemaLocation="https://cdds.io/config https://raw.githubusercontent.com/eclipse-cyclonedds/cyclonedds/releases/0.10.x/etc/cyclonedds.xsd">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <DontRoute>true</DontRoute>
    </General>
    <Discovery>
      <!-- Without multicast, discovery sends to the unicast ports of participant indices
           0..MaxAutoParticipantIndex at each peer; every process takes the lowest free index. -->
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>31</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
