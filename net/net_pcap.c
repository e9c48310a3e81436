/* SPDX-License-Identifier: MIT
 * DIS logs as pcap files through libpcap: every PDU sent and received,
 * wrapped in the IPv4 and UDP headers it travelled with (link type RAW), so
 * that Wireshark and tshark read them as captured traffic; and the replay
 * of such a file (or of a capture made by tcpdump or Wireshark) into an
 * exercise. */
#define _GNU_SOURCE
#include "net.h"
#include "net_internal.h"

#include <arpa/inet.h>
#include <errno.h>
#include <math.h>
#include <pcap/pcap.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <time.h>
#include <unistd.h>

struct net_pcap_writer {
    pcap_t *dead;
    pcap_dumper_t *dump;
    char path[4096], tmp[4200];
    uint16_t ip_id;
};

net_pcap_writer *net_pcap_writer_open(const char *path, char *err, size_t err_size)
{
    net_pcap_writer *w = calloc(1, sizeof *w);
    if (!w) {
        snprintf(err, err_size, "out of memory");
        return NULL;
    }
    snprintf(w->path, sizeof w->path, "%s", path);
    snprintf(w->tmp, sizeof w->tmp, "%s.tmp.%ld", path, (long)getpid());
    w->dead = pcap_open_dead(DLT_RAW, 65535);
    w->dump = w->dead ? pcap_dump_open(w->dead, w->tmp) : NULL;
    if (!w->dump) {
        snprintf(err, err_size, "%s: cannot write: %s", path,
                 w->dead ? pcap_geterr(w->dead) : "libpcap refused");
        if (w->dead)
            pcap_close(w->dead);
        free(w);
        return NULL;
    }
    return w;
}

static uint16_t ip_checksum(const uint8_t *h, size_t n)
{
    uint32_t s = 0;
    for (size_t i = 0; i + 1 < n; i += 2)
        s += (uint32_t)(h[i] << 8 | h[i + 1]);
    while (s >> 16)
        s = (s & 0xffff) + (s >> 16);
    return (uint16_t)~s;
}

int net_pcap_write(net_pcap_writer *w, const struct sockaddr_in *from,
                   const struct sockaddr_in *to, const uint8_t *data, size_t n)
{
    if (n > 65535 - 28)
        return -1;
    uint8_t pkt[65536];
    const size_t total = 28 + n;
    memset(pkt, 0, 28);
    pkt[0] = 0x45; /* IPv4, 20-byte header */
    pkt[2] = (uint8_t)(total >> 8);
    pkt[3] = (uint8_t)total;
    w->ip_id++;
    pkt[4] = (uint8_t)(w->ip_id >> 8);
    pkt[5] = (uint8_t)w->ip_id;
    pkt[6] = 0x40; /* don't fragment */
    pkt[8] = 1;    /* TTL */
    pkt[9] = 17;   /* UDP */
    memcpy(pkt + 12, &from->sin_addr.s_addr, 4);
    memcpy(pkt + 16, &to->sin_addr.s_addr, 4);
    const uint16_t c = ip_checksum(pkt, 20);
    pkt[10] = (uint8_t)(c >> 8);
    pkt[11] = (uint8_t)c;
    memcpy(pkt + 20, &from->sin_port, 2);
    memcpy(pkt + 22, &to->sin_port, 2);
    const size_t ulen = 8 + n;
    pkt[24] = (uint8_t)(ulen >> 8);
    pkt[25] = (uint8_t)ulen;
    /* UDP checksum 0: "not computed", which IPv4 allows. */
    memcpy(pkt + 28, data, n);
    struct pcap_pkthdr h;
    gettimeofday(&h.ts, NULL);
    h.caplen = h.len = (bpf_u_int32)total;
    pcap_dump((u_char *)w->dump, &h, pkt);
    return 0;
}

int net_pcap_writer_close(net_pcap_writer *w, int keep, char *err, size_t err_size)
{
    if (!w)
        return 0;
    int rc = 0;
    if (pcap_dump_flush(w->dump) != 0) {
        rc = -1;
        if (err)
            snprintf(err, err_size, "%s: write failed", w->path);
    }
    pcap_dump_close(w->dump);
    pcap_close(w->dead);
    if (rc == 0 && keep) {
        if (rename(w->tmp, w->path) != 0) {
            if (err)
                snprintf(err, err_size, "%s: cannot rename into place: %s", w->path,
                         strerror(errno));
            rc = -1;
            remove(w->tmp);
        }
    } else {
        remove(w->tmp);
    }
    free(w);
    return rc;
}

/* The UDP payload of one captured frame, or NULL (not IPv4/UDP, or cut). */
static const uint8_t *udp_payload(int linktype, const uint8_t *p, size_t caplen, size_t *n)
{
    size_t off;
    switch (linktype) {
    case DLT_RAW:
    case 228: /* LINKTYPE_IPV4 */
        off = 0;
        break;
    case DLT_EN10MB:
        if (caplen < 14 || p[12] != 0x08 || p[13] != 0x00)
            return NULL;
        off = 14;
        break;
    case DLT_NULL:
    case DLT_LOOP:
        off = 4;
        break;
    case DLT_LINUX_SLL:
        if (caplen < 16 || p[14] != 0x08 || p[15] != 0x00)
            return NULL;
        off = 16;
        break;
    default:
        return NULL;
    }
    if (caplen < off + 20 || (p[off] >> 4) != 4)
        return NULL;
    const size_t ihl = (size_t)(p[off] & 15) * 4;
    if (ihl < 20 || p[off + 9] != 17 || caplen < off + ihl + 8)
        return NULL;
    const size_t ulen = (size_t)(p[off + ihl + 4] << 8 | p[off + ihl + 5]);
    if (ulen < 8 || caplen < off + ihl + ulen)
        return NULL;
    *n = ulen - 8;
    return p + off + ihl + 8;
}

long net_pcap_each(const char *path,
                   void (*fn)(void *user, double t, const uint8_t *data, size_t n),
                   void *user, char *err, size_t err_size)
{
    char ebuf[PCAP_ERRBUF_SIZE] = "";
    pcap_t *p = pcap_open_offline(path, ebuf);
    if (!p) {
        snprintf(err, err_size, "%s: %s", path, ebuf);
        return -1;
    }
    const int lt = pcap_datalink(p);
    long count = 0;
    struct pcap_pkthdr *h;
    const u_char *data;
    int r;
    while ((r = pcap_next_ex(p, &h, &data)) == 1) {
        size_t n;
        const uint8_t *u = udp_payload(lt, data, h->caplen, &n);
        if (!u)
            continue;
        fn(user, (double)h->ts.tv_sec + (double)h->ts.tv_usec * 1e-6, u, n);
        count++;
    }
    if (r == -1) {
        snprintf(err, err_size, "%s: %s", path, pcap_geterr(p));
        pcap_close(p);
        return -1;
    }
    pcap_close(p);
    return count;
}

typedef struct player {
    int fd;
    struct sockaddr_in to;
    double speed;
    double t_first, wall_first;
    long sent, failed;
} player;

static double mono(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static void play_one(void *user, double t, const uint8_t *data, size_t n)
{
    player *pl = user;
    if (pl->sent + pl->failed == 0) {
        pl->t_first = t;
        pl->wall_first = mono();
    }
    if (pl->speed > 0) {
        const double due = pl->wall_first + (t - pl->t_first) / pl->speed;
        double now = mono();
        if (due > now) {
            struct timespec ts;
            const double d = due - now;
            ts.tv_sec = (time_t)d;
            ts.tv_nsec = (long)((d - floor(d)) * 1e9);
            while (nanosleep(&ts, &ts) == -1 && errno == EINTR) {
            }
        }
    }
    if (sendto(pl->fd, data, n, 0, (struct sockaddr *)&pl->to, sizeof pl->to) == (ssize_t)n)
        pl->sent++;
    else
        pl->failed++;
}

long net_pcap_play(const char *path, const char *host, int port, double speed, char *err,
                   size_t err_size)
{
    player pl;
    memset(&pl, 0, sizeof pl);
    pl.speed = speed;
    pl.to.sin_family = AF_INET;
    pl.to.sin_port = htons((uint16_t)port);
    if (inet_pton(AF_INET, host, &pl.to.sin_addr) != 1) {
        snprintf(err, err_size, "--dis: '%s' is not an IPv4 address", host);
        return -1;
    }
    pl.fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (pl.fd < 0) {
        snprintf(err, err_size, "socket: %s", strerror(errno));
        return -1;
    }
    const uint32_t a = ntohl(pl.to.sin_addr.s_addr);
    const int one = 1;
    if ((a >> 28) == 14) {
        struct in_addr ifa;
        inet_pton(AF_INET, "127.0.0.1", &ifa);
        const unsigned char ttl = 1;
        setsockopt(pl.fd, IPPROTO_IP, IP_MULTICAST_IF, &ifa, sizeof ifa);
        setsockopt(pl.fd, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl);
    } else if ((a & 0xff) == 0xff) {
        setsockopt(pl.fd, SOL_SOCKET, SO_BROADCAST, &one, sizeof one);
    }
    long n = net_pcap_each(path, play_one, &pl, err, err_size);
    close(pl.fd);
    if (n < 0)
        return -1;
    if (pl.failed) {
        snprintf(err, err_size, "%ld of %ld datagrams could not be sent", pl.failed, n);
        return -1;
    }
    return pl.sent;
}
