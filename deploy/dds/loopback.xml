<?xml version="1.0" encoding="UTF-8"?>
<!-- The profile of lungstream's tests: lungstream.xml's large-sample settings,
     on the loopback interface only, discovery by unicast to 127.0.0.1 (no
     multicast, no other host). Tests pick a domain id each, so they can run
     in parallel. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
      <FragmentSize>62000B</FragmentSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>40</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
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
