<?xml version="1.0" encoding="UTF-8" ?>
<!-- swarm-seek: the Fast DDS participant profile run_swarm.sh gives its nodes (unless
     FASTRTPS_DEFAULT_PROFILES_FILE / FASTDDS_DEFAULT_PROFILES_FILE is already set).
     Ten processes start at once; a participant that misses another's initial
     announcements otherwise waits for the next periodic one (3 s by default).
     More initial announcements and a 0.5 s period cut a run's start-up by about 3 s.
     Writers heartbeat every 0.5 s (3 s by default), so the readers' acknowledgements the
     simulator waits for after the last step come within 0.5 s. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="swarm_seek_quick_discovery" is_default_profile="true">
    <rtps>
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
