<?xml version="1.0" encoding="UTF-8" ?>
<!-- Default participant of the simulator's processes: Fast DDS's built-in transports
     (shared memory between processes of one host, UDPv4 with multicast discovery across
     hosts), with a short lease so a killed participant is forgotten within 3 s.
     Use: FASTRTPS_DEFAULT_PROFILES_FILE=deploy/fastdds/default.xml (Fast DDS 2.9). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="auvsim_default" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <leaseDuration>
              <sec>3</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>1</sec>
            </leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
