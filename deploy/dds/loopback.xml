<?xml version="1.0" encoding="UTF-8"?>
<!-- The set-up langground uses when no profile is given, as a Fast DDS 2.9 XML profile: shared
     memory plus UDP on 127.0.0.1, discovery by unicast to 127.0.0.1 only (nothing is sent to a
     multicast group). A starting point for custom profiles:
       langground-server --profile deploy/dds/loopback.xml -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>langground_shm</transport_id>
        <type>SHM</type>
        <!-- room for every frame in flight (a 640x480 frame is 900 KiB) -->
        <segment_size>33554432</segment_size>
        <maxMessageSize>4194304</maxMessageSize>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>langground_udp_lo</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <maxInitialPeersRange>16</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="langground_loopback" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>langground_shm</transport_id>
          <transport_id>langground_udp_lo</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
          <discovery_config>
            <leaseDuration><sec>6</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
            <initialAnnouncements><count>8</count><period><nanosec>50000000</nanosec></period></initialAnnouncements>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
