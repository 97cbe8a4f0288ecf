<?xml version="1.0" encoding="UTF-8"?>
<!-- lungstream on one subnet whose switches forward multicast (IGMP snooping
     set up): discovery by SPDP multicast, no peers to list, and one multicast
     send reaches every headset. Set CYCLONEDDS_URI=file://$PWD/deploy/dds/multicast.xml.
     Choosing between this and unicast.xml: deploy/dds/README.md. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <AllowMulticast>true</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
      <FragmentSize>62000B</FragmentSize>
    </General>
    <Discovery>
      <SPDPInterval>1s</SPDPInterval>
      <LeaseDuration>1500ms</LeaseDuration>
    </Discovery>
    <Internal>
      <SocketReceiveBufferSize max="8MB"/>
      <SocketSendBufferSize max="2MB"/>
      <Watermarks>
        <WhcHigh>32MB</WhcHigh>
        <WhcLow>4MB</WhcLow>
        <WhcHighInit>4MB</WhcHighInit>
      </Watermarks>
      <DefragReliableMaxSamples>64</DefragReliableMaxSamples>
      <DefragUnreliableMaxSamples>16</DefragUnreliableMaxSamples>
    </Internal>
  </Domain>
</CycloneDDS>
