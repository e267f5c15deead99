"""Hostile clients of a view server, all at once (view_test.py and bench/view_bench.py): 50
connections at once, a client that subscribes to everything and never reads, garbage (text that
is no JSON, an unknown op, a client publish, a binary message, then bytes that are no WebSocket
frame), and a 100 MB frame. Written on plain sockets, byte by byte (RFC 6455 client frames).
"""

import asyncio
import json
import socket
import time

import websockets


def ws_key_request(port):
    return ("GET / HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
            "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
            "Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n" % port).encode()


def frame(opcode, payload, length=None):
    """A masked client frame (mask key 0, so the payload goes as it is)."""
    n = len(payload) if length is None else length
    head = bytes([0x80 | opcode])
    if n < 126:
        head += bytes([0x80 | n])
    elif n < 65536:
        head += bytes([0x80 | 126]) + n.to_bytes(2, "big")
    else:
        head += bytes([0x80 | 127]) + n.to_bytes(8, "big")
    return head + b"\0\0\0\0" + payload


async def raw_client(port, rcvbuf=None):
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    if rcvbuf:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, rcvbuf)
    s.setblocking(False)
    await asyncio.get_running_loop().sock_connect(s, ("127.0.0.1", port))
    reader, writer = await asyncio.open_connection(sock=s)
    writer.write(ws_key_request(port))
    head = await asyncio.wait_for(reader.readuntil(b"\r\n\r\n"), 10)
    return reader, writer, head


async def read_frame(reader, timeout=5.0):
    h = await asyncio.wait_for(reader.readexactly(2), timeout)
    n = h[1] & 0x7F
    if n == 126:
        n = int.from_bytes(await reader.readexactly(2), "big")
    elif n == 127:
        n = int.from_bytes(await reader.readexactly(8), "big")
    return h[0] & 0x0F, await asyncio.wait_for(reader.readexactly(n), timeout)


async def closed_within(reader, seconds):
    """True if the server ends the stream within `seconds` (what arrives meanwhile is read)."""
    end = time.monotonic() + seconds
    try:
        while True:
            left = end - time.monotonic()
            if left <= 0:
                return False
            if not await asyncio.wait_for(reader.read(65536), left):
                return True
    except asyncio.TimeoutError:
        return False
    except ConnectionError:
        return True


async def attack(port, good):
    """Runs every attack; `good` (a FoxgloveClient) must go on receiving meanwhile."""
    url = "ws://127.0.0.1:%d/" % port
    before = len(good.messages)
    out = {}

    # 50 connections at once, each held for 2 s.
    async def one():
        try:
            async with websockets.connect(url, subprotocols=["foxglove.websocket.v1"],
                                          open_timeout=15) as ws:
                await asyncio.wait_for(ws.recv(), 10)  # serverInfo
                await asyncio.sleep(2.0)
                return "accepted"
        except websockets.InvalidStatusCode as e:
            return "refused %d" % e.status_code
        except Exception as e:  # noqa: BLE001 - every other outcome is reported as is
            return "error %s" % type(e).__name__
    outcomes = await asyncio.gather(*[one() for _ in range(50)])
    out["fifty"] = {o: outcomes.count(o) for o in set(outcomes)}

    # A client that subscribes to everything and never reads (a 4 kB receive buffer).
    reader, writer, head = await raw_client(port, rcvbuf=4096)
    subs = [{"id": i + 1, "channelId": i} for i in range(12)]
    writer.write(frame(1, json.dumps({"op": "subscribe", "subscriptions": subs}).encode()))
    out["never_reads_head"] = head.split(b"\r\n")[0].decode()
    out["never_reads"] = (reader, writer)

    # Garbage: text that is no JSON, an unknown op, a client publish, a binary message, then
    # bytes that are no WebSocket frame at all.
    reader, writer, head = await raw_client(port)
    for f in (frame(1, b"{not json"), frame(1, b'{"op":"frobnicate"}'),
              frame(1, b'{"op":"advertise","channels":[{"id":1,"topic":"/cmd"}]}'),
              frame(2, b"\x01\x01\x00\x00\x00hello")):
        writer.write(f)
    statuses = []
    try:
        while len(statuses) < 4:
            op, payload = await read_frame(reader)
            if op == 1 and json.loads(payload).get("op") == "status":
                statuses.append(json.loads(payload))
    except (asyncio.TimeoutError, asyncio.IncompleteReadError):
        pass
    out["garbage_statuses"] = [s["level"] for s in statuses]
    writer.write(b"\xff" * 64)
    out["garbage_closed"] = await closed_within(reader, 10)
    writer.close()

    # A 100 MB frame: its header, then as much of it as the server takes.
    reader, writer, head = await raw_client(port)
    writer.write(frame(1, b"", length=100 << 20))
    sent, chunk = 0, b"\0" * (1 << 20)
    t = time.monotonic()
    try:
        while sent < (100 << 20) and time.monotonic() - t < 20:
            writer.write(chunk)
            await asyncio.wait_for(writer.drain(), 5)
            sent += len(chunk)
            if reader.at_eof():
                break
    except (ConnectionError, asyncio.TimeoutError):
        pass
    out["big_sent_mb"] = sent >> 20
    out["big_closed"] = await closed_within(reader, 10)
    writer.close()

    # The good client went on receiving through all of it.
    await asyncio.sleep(2.0)
    out["good_during"] = len(good.messages) - before
    return out
