<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS 2.9 XML profile equal to rgbdflow's built-in `transport: loopback`:
     shared memory (16 MB segment) + UDPv4 bound to 127.0.0.1 with initial peer
     127.0.0.1. Copy and edit it (e.g. another interface, discovery server) and pass
       extensions: { dds: { profile: loopback.xml, profile_name: rgbdflow_loopback } }
     or `rgbdflow monitor --profile loopback.xml`. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>rgbdflow_shm</transport_id>
        <type>SHM</type>
        <segment_size>16777216</segment_size>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>rgbdflow_udp_loopback</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="rgbdflow_loopback" is_default_profile="true">
      <rtps>
        <builtin>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
        <userTransports>
          <transport_id>rgbdflow_shm</transport_id>
          <transport_id>rgbdflow_udp_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
