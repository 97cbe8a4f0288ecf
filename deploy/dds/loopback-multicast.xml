<?xml version="1.0" encoding="UTF-8"?>
<!-- loopback.xml with multicast: for a network namespace whose loopback
     interface has multicast switched on (tests/bench/stream-multicast.sh makes
     one). Discovery and data go to 239.255.0.1, so the server sends each
     sample once however many clients read it, as on a real network. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo" multicast="true"/>
      </Interfaces>
      <AllowMulticast>true</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
      <FragmentSize>62000B</FragmentSize>
    </General>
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
