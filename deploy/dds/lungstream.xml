<?xml version="1.0" encoding="UTF-8"?>
<!-- lungstream's Cyclone DDS profile for samples of several megabytes (a
     StreamInfo with its deformation basis is ~4.7 MB at 1M vertices, a
     keyframe ~1 MB). Use it with CYCLONEDDS_URI=file://$PWD/deploy/dds/lungstream.xml
     or the programs' dds-config option. Every setting and its reason: deploy/dds/README.md.
     It secures nothing: with this profile alone a domain is unsecured, for
     loopback and closed test networks only. DDS Security comes from each
     program's security folder option (docs/security.md); lungstream-server
     refuses a Security section in this file, whose files it could not check. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <!-- 64 kB UDP datagrams: a 1 MB sample is 16 datagrams instead of ~780
           of the default 1344 B fragments (ddsperf, loopback: 3.0 -> 6.8 Gbit/s). -->
      <MaxMessageSize>65500B</MaxMessageSize>
      <FragmentSize>62000B</FragmentSize>
    </General>
    <Internal>
      <!-- A burst of 64 kB datagrams must fit the kernel's receive buffer, or
           fragments are dropped and reliable samples are repaired slowly. -->
      <SocketReceiveBufferSize min="4MB"/>
      <SocketSendBufferSize min="2MB"/>
      <!-- Writer history: let a few multi-megabyte samples be in flight
           before a reliable write blocks (max_blocking_time 100 ms). -->
      <Watermarks>
        <WhcHigh>32MB</WhcHigh>
        <WhcLow>4MB</WhcLow>
        <WhcHighInit>4MB</WhcHighInit>
      </Watermarks>
      <!-- Reassemble more large reliable samples at once. -->
      <DefragReliableMaxSamples>64</DefragReliableMaxSamples>
      <DefragUnreliableMaxSamples>16</DefragUnreliableMaxSamples>
    </Internal>
  </Domain>
</CycloneDDS>
