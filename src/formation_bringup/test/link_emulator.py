#!/usr/bin/env python3
"""A bad link between two network interfaces, in user space: every Ethernet frame that arrives on
one is sent out of the other after a fixed delay, or lost with a given probability, both ways.

What `tc qdisc add ... netem delay 200ms loss 10%` does on each side of a link, for kernels built
without sch_netem (this one: "Specified qdisc kind is unknown"). hosts_check.py puts it between a
robot's veth and the lab's bridge. Both interfaces must have their segmentation offloads off
(ethtool -K IF tso off gso off gro off), so that no frame is larger than the MTU.

    link_emulator.py IF_A IF_B [--delay S] [--loss P] [--seed N]   (root; runs until SIGTERM)
Prints one line at the end: frames forwarded and lost each way."""
import argparse
import heapq
import random
import select
import signal
import socket
import sys
import time

ETH_P_ALL = 0x0003
PACKET_OUTGOING = 4      # a frame this host sent (our own forwarding among them): not forwarded


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('a')
    ap.add_argument('b')
    ap.add_argument('--delay', type=float, default=0.2, help='s added to every frame, each way')
    ap.add_argument('--loss', type=float, default=0.1, help='probability that a frame is lost, each way')
    ap.add_argument('--seed', type=int, default=0)
    args = ap.parse_args()
    if not (args.delay >= 0 and 0 <= args.loss < 1):
        ap.error('--delay must be >= 0 and --loss in [0, 1)')
    rng = random.Random(args.seed)
    socks = {}
    for name in (args.a, args.b):
        s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(ETH_P_ALL))
        s.bind((name, 0))
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4 << 20)
        socks[name] = s
    other = {socks[args.a]: socks[args.b], socks[args.b]: socks[args.a]}
    names = {socks[args.a]: args.a, socks[args.b]: args.b}
    counts = {n: {'forwarded': 0, 'lost': 0, 'failed': 0} for n in (args.a, args.b)}
    queue = []
    seq = 0
    running = [True]
    signal.signal(signal.SIGTERM, lambda *_: running.__setitem__(0, False))
    signal.signal(signal.SIGINT, lambda *_: running.__setitem__(0, False))
    print('link_emulator: %s <-> %s, delay %g s, loss %g each way' % (args.a, args.b, args.delay, args.loss), flush=True)
    while running[0]:
        now = time.monotonic()
        while queue and queue[0][0] <= now:
            _, _, out, frame, src = heapq.heappop(queue)
            try:
                out.send(frame)
                counts[src]['forwarded'] += 1
            except OSError:
                counts[src]['failed'] += 1
        timeout = max(0.0, queue[0][0] - now) if queue else 0.5
        try:
            ready, _, _ = select.select(list(other), [], [], timeout)
        except InterruptedError:
            continue
        for s in ready:
            frame, addr = s.recvfrom(65536)
            if addr[2] == PACKET_OUTGOING:
                continue
            if rng.random() < args.loss:
                counts[names[s]]['lost'] += 1
                continue
            seq += 1
            heapq.heappush(queue, (time.monotonic() + args.delay, seq, other[s], frame, names[s]))
    print('link_emulator: from %s %s; from %s %s' % (args.a, counts[args.a], args.b, counts[args.b]), flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
