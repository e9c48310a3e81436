# net: the DIS link (IEEE 1278.1-2012): PDU codec, geodesy through PROJ,
# dead reckoning, the socket's I/O thread, pcap logs through libpcap.
add_library(auvsim_net STATIC
  net_pdu.c
  net_geo.c
  net_dr.c
  net_link.c
  net_pcap.c)
add_library(auvsim::net ALIAS auvsim_net)
target_include_directories(auvsim_net PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(auvsim_net PRIVATE auvsim_flags PkgConfig::PROJ PkgConfig::PCAP
  PUBLIC auvsim_dynamics auvsim_terrain Threads::Threads m)
