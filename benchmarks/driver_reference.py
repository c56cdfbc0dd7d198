#!/usr/bin/env python3
"""Loopback reference for bench_driver's CommandRoundTrip: the round trip of a bare TCP
ping-pong in Python (TCP_NODELAY, one 9-byte request and one 24-byte reply, the sizes of an
encoded clear_fault frame and its ack), with the echo server on a thread of its own. It has no
framing, CRC or parsing: it is the floor a protocol on loopback TCP sits on, as seen from Python.

Usage: /usr/bin/python3 benchmarks/driver_reference.py [--seconds S]
Prints the mean round trip in microseconds."""
import argparse
import socket
import threading
import time


def serve(listener):
    conn, _ = listener.accept()
    conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    reply = b"r" * 24
    with conn:
        while True:
            data = conn.recv(64)
            if not data:
                return
            conn.sendall(reply)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=2.0)
    args = parser.parse_args()
    listener = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    listener.bind(("127.0.0.1", 0))
    listener.listen(1)
    threading.Thread(target=serve, args=(listener,), daemon=True).start()
    client = socket.create_connection(listener.getsockname())
    client.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    request = b"q" * 9
    n = 0
    start = time.perf_counter()
    while time.perf_counter() - start < args.seconds:
        client.sendall(request)
        got = 0
        while got < 24:
            got += len(client.recv(64))
        n += 1
    elapsed = time.perf_counter() - start
    client.close()
    print(f"python loopback ping-pong: {1e6 * elapsed / n:.1f} us per round trip ({n} round trips)")


if __name__ == "__main__":
    main()
