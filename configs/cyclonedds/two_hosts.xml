<?xml version="1.0" encoding="UTF-8"?>
<!-- ffmpc's Cyclone DDS configuration for a controller and a plant on two hosts (or two network
     namespaces): DDS is pinned to one interface, multicast stays off, and discovery goes by
     unicast to the other host. Cyclone expands the two environment variables when it reads this
     file:
       FFMPC_DDS_INTERFACE  this host's interface towards the other host (e.g. eth1, veth-ffmpc)
       FFMPC_DDS_PEER       the other host's address on that link (e.g. 10.77.0.2)
     Use it with CYCLONEDDS_URI=file://<repo>/configs/cyclonedds/two_hosts.xml on both hosts.
     See docs/dds.md. -->
<CycloneDDS xmlns="https://cdds.io/config"
            xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:schemaLocation="https://cdds.io/config https://raw.githubusercontent.com/eclipse-cyclonedds/cyclonedds/releases/0.10.x/etc/cyclonedds.xsd">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="${FFMPC_DDS_INTERFACE}"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <DontRoute>true</DontRoute>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>31</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="${FFMPC_DDS_PEER}"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
