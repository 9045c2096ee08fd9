<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS participant profile used by env.sh and the test harness.
     With Fast DDS defaults a process that joins late took 2.4 to 3.2 s to match on this kind of
     machine (shared/notes/ros2-from-pypi.md); more initial announcements, 100 ms apart, make
     discovery near-immediate. Tests still wait for matches, this only makes the wait short. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="paip_fast_discovery" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <initialAnnouncements>
            <count>20</count>
            <period>
              <nanosec>100000000</nanosec>
            </period>
          </initialAnnouncements>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
</profiles>
