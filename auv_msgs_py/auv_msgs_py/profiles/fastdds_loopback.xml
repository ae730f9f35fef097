<?xml version="1.0" encoding="UTF-8" ?>
<!--
  auv-adrc: user data over UDP on the loopback interface, for ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
  (auv_msgs_py/transport.py says when it is used and why).

  With a non-empty default unicast locator list a participant announces only these locators for
  its endpoints' data, so no writer pushes into its shared-memory ports. Discovery, and the
  transports themselves, stay as rmw_fastrtps sets them for LOCALHOST.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="auv_adrc_loopback" is_default_profile="true">
    <rtps>
      <defaultUnicastLocatorList>
        <locator>
          <udpv4>
            <address>127.0.0.1</address>
          </udpv4>
        </locator>
      </defaultUnicastLocatorList>
    </rtps>
  </participant>
</profiles>
