<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS defaults of the test suite (test/hypoid_testing/env.py sets
  FASTRTPS_DEFAULT_PROFILES_FILE to this file for the tests and their child processes).

  Discovery: after its first few announcements a participant announces itself every 3 s by
  default; one that missed the first ones (a process starting beside a running one) is
  then found only at the next: 0 to 2.6 s per start-up, 1.2 s on average over eight starts
  here. Announcing every 0.25 s finds it within about 0.2 s.

  Acknowledgements: a reliable writer's periodic heartbeat (3 s by default) is what makes a
  reader acknowledge the last samples, so a writer waiting for all acknowledgements (the
  replay at its end) waited up to 3 s; with a heartbeat every 0.1 s it waits 0.1 s.

  Transports, QoS (from the code, as always), the lease duration and the discovery range
  (LOCALHOST, from the environment) keep their settings.

  Copyright 2026 The hypoid_ros Authors
  Licensed under the Apache License, Version 2.0
  (http://www.apache.org/licenses/LICENSE-2.0).
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="hypoid_test_participant" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <leaseAnnouncement>
            <sec>0</sec>
            <nanosec>250000000</nanosec>
          </leaseAnnouncement>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
  <data_writer profile_name="hypoid_test_writer" is_default_profile="true">
    <times>
      <heartbeatPeriod>
        <sec>0</sec>
        <nanosec>100000000</nanosec>
      </heartbeatPeriod>
    </times>
  </data_writer>
</profiles>
