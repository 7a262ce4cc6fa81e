<?xml version="1.0" encoding="UTF-8" ?>
<!-- swarm-seek: the Fast DDS participant profile of scripts/multihost.sh. As
     fastdds_discovery.xml (quick initial announcements, 0.5 s heartbeats), and UDPv4 only: the
     "hosts" are network namespaces of one machine, where Fast DDS would
     otherwise move data through shared memory and around the links (and
     their packet loss) under test. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>swarm_seek_udp</transport_id>
      <type>UDPv4</type>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="swarm_seek_multihost" is_default_profile="true">
    <rtps>
      <useBuiltinTransports>false</useBuiltinTransports>
      <userTransports>
        <transport_id>swarm_seek_udp</transport_id>
      </userTransports>
      <builtin>
        <discovery_config>
          <initialAnnouncements>
            <count>20</count>
            <period><sec>0</sec><nanosec>100000000</nanosec></period>
          </initialAnnouncements>
          <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
  <data_writer profile_name="swarm_seek_writer" is_default_profile="true">
    <times>
      <heartbeatPeriod><sec>0</sec><nanosec>500000000</nanosec></heartbeatPeriod>
    </times>
  </data_writer>
</profiles>
