<?xml version="1.0" encoding="UTF-8"?>
<!-- lungstream on a network without multicast (hospital switches, Wi-Fi,
     rooms on different subnets): discovery by unicast to explicit peers.
     Each host names the others it must find in LUNGSTREAM_DDS_PEER (a client:
     the server's address or DNS name; the server: any one client, or itself).
     Set CYCLONEDDS_URI=file://$PWD/deploy/dds/unicast.xml. Why each setting:
     deploy/dds/README.md. Large-sample settings as in lungstream.xml. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <AllowMulticast>false</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
      <!-- One IP packet per fragment: on a lossy link a lost packet costs one
           fragment, not 62 kB (deploy/dds/README.md, docs/deployment.md). -->
      <FragmentSize>1344B</FragmentSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="${LUNGSTREAM_DDS_PEER:-127.0.0.1}"/>
      </Peers>
      <!-- A restarted server is found again within a second, not Cyclone's 30 s. -->
      <SPDPInterval>1s</SPDPInterval>
      <!-- A server that died without a goodbye is declared gone after 1.5 s. -->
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
