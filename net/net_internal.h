/* SPDX-License-Identifier: MIT
 * net/ internals shared between its files (not part of the contract). */
#ifndef AUVSIM_NET_INTERNAL_H
#define AUVSIM_NET_INTERNAL_H

#include <netinet/in.h>
#include <stddef.h>
#include <stdint.h>

typedef struct net_pcap_writer net_pcap_writer;

/* A pcap file (raw IPv4 link type) written under a temporary name. */
net_pcap_writer *net_pcap_writer_open(const char *path, char *err, size_t err_size);
/* One UDP datagram from `from` to `to`, stamped with the wall clock. */
int net_pcap_write(net_pcap_writer *w, const struct sockaddr_in *from,
                   const struct sockaddr_in *to, const uint8_t *data, size_t n);
/* keep: rename into place; else remove. -1 with err set when writing failed. */
int net_pcap_writer_close(net_pcap_writer *w, int keep, char *err, size_t err_size);

#endif
