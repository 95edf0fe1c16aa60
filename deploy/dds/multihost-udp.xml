<?xml version="1.0" encoding="UTF-8"?>
<!-- Servers and clients on several hosts, simple discovery by unicast to a list of peers (no
     multicast). Replace the peer addresses with the hosts of your deployment, use the same file
     on every host, and pass it to both sides:
       langground-server --profile deploy/dds/multihost-udp.xml --domain 7
       ClientOptions{.domain = 7, .profile_file = "deploy/dds/multihost-udp.xml"}
     Processes on one host still exchange data over shared memory. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>langground_shm</transport_id>
        <type>SHM</type>
        <segment_size>33554432</segment_size>
        <maxMessageSize>4194304</maxMessageSize>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>langground_udp</transport_id>
        <type>UDPv4</type>
        <!-- large frames need large socket buffers (capped by net.core.rmem_max / wmem_max) -->
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <maxInitialPeersRange>16</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="langground_multihost" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>langground_shm</transport_id>
          <transport_id>langground_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <initialPeersList>
            <!-- one entry per host that runs langground processes (placeholders) -->
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
            <!-- <locator><udpv4><address>HOST_B_ADDRESS</address></udpv4></locator> -->
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
