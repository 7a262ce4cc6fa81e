<?xml version="1.0" encoding="UTF-8" ?>
<!-- swarm-seek: fastdds_discovery.xml for runs of more than 30 processes on one machine (the launcher
     picks it): its UDP transport tries the unicast ports of 120 participant ids on each initial peer
     (localhost), where the built-in one tries 32 and the 33rd participant would find only the first 32.
     That costs each participant about 0.7 % of a core in announcements.
     fastdds_discovery.xml: the Fast DDS participant profile run_swarm.sh gives its nodes (unless
     FASTRTPS_DEFAULT_PROFILES_FILE / FASTDDS_DEFAULT_PROFILES_FILE is already set).
     Ten processes start at once; a participant that misses another's initial
     announcements otherwise waits for the next periodic one (3 s by default).
     More initial announcements and a 0.5 s period cut a run's start-up by about 3 s.
     Writers heartbeat every 0.5 s (3 s by default), so the readers' acknowledgements the
     simulator waits for after the last step come within 0.5 s. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>swarm_seek_shm</transport_id>
      <type>SHM</type>
    </transport_descriptor>
    <transport_descriptor>
      <transport_id>swarm_seek_udp</transport_id>
      <type>UDPv4</type>
      <maxInitialPeersRange>120</maxInitialPeersRange>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="swarm_seek_quick_discovery" is_default_profile="true">
    <rtps>
      <useBuiltinTransports>false</useBuiltinTransports>
      <userTransports>
        <transport_id>swarm_seek_shm</transport_id>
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
