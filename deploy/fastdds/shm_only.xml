<?xml version="1.0" encoding="UTF-8" ?>
<!-- Shared-memory-only participant for tests and single-host runs: nothing goes to the
     network. Short lease so a killed participant is forgotten within 3 s.
     Use: FASTRTPS_DEFAULT_PROFILES_FILE=deploy/fastdds/shm_only.xml (Fast DDS 2.9). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>auvsim_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="auvsim_shm" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>auvsim_shm</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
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
