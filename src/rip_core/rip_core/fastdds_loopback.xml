<?xml version="1.0" encoding="UTF-8" ?>
<!-- SPDX-FileCopyrightText: 2026 RIP stack maintainers
     SPDX-License-Identifier: Apache-2.0 -->
<!--
  The stack's Fast DDS participant profile (rip_core.transport): UDPv4 on the loopback
  interface only, discovery by unicast to 127.0.0.1, no shared-memory transport.
  The participant's housekeeping threads (timed events: announcements, heartbeats,
  retransmissions; the sender of asynchronous writers) run under the default scheduler. A
  process of the loop under SCHED_FIFO reads a copy with SCHED_FIFO 1 for them instead
  (rip_core.transport.realtime_profile): below the loop's threads, which inherit the
  process's priority, and above everything else. The threads that receive data keep the
  process's scheduling (rip_core.runtime). No priority is given here: under the default
  scheduler Fast DDS would apply it as the thread's nice value, which a process started
  under `nice` without privileges may not lower.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>rip_loopback_udpv4</transport_id>
        <type>UDPv4</type>
        <!-- participants one host can hold (rmw_fastrtps uses 32 for LOCALHOST too) -->
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="rip_loopback" is_default_profile="true">
      <rtps>
        <builtin>
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
        <userTransports>
          <transport_id>rip_loopback_udpv4</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <timed_events_thread>
          <scheduling_policy>0</scheduling_policy>
        </timed_events_thread>
        <builtin_controllers_sender_thread>
          <scheduling_policy>0</scheduling_policy>
        </builtin_controllers_sender_thread>
      </rtps>
    </participant>
  </profiles>
</dds>
