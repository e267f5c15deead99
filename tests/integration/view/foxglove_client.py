"""A Foxglove WebSocket protocol client on python3-websockets (not the project's code): connects
with the subprotocol foxglove.websocket.v1, lists the advertised channels, subscribes, and
decodes every message by its channel's advertised JSON Schema (python3-jsonschema). Used by
the view's integration test (view_test.py) and its benchmark (bench/view_bench.py).
"""

import asyncio
import json
import struct

import jsonschema
import websockets

SUBPROTOCOL = "foxglove.websocket.v1"


class Received:
    """One message: its channel's topic, the receive time it carried (ns) and its JSON text."""

    __slots__ = ("topic", "log_time", "payload")

    def __init__(self, topic, log_time, payload):
        self.topic = topic
        self.log_time = log_time
        self.payload = payload


class FoxgloveClient:
    """Collects what a view server sends until it closes (or `stop` is set)."""

    def __init__(self, url, topics=None, validate=True):
        self.url = url
        self.topics = topics            # None: every channel
        self.validate = validate
        self.server_info = None
        self.channels = {}              # id -> advertised channel
        self.validators = {}            # channel id -> jsonschema validator
        self.messages = []              # Received, in order
        self.invalid = []               # (topic, error) of messages that fail their schema
        self.statuses = []              # status messages
        self.time_ns = None             # the newest Time message
        self.bytes = 0
        self.playback = None            # the newest /playback message (a replay)
        self.stop = asyncio.Event()
        self.closed_by_server = False
        self._subs = {}                 # subscription id -> channel id
        self.ws = None

    async def run(self, on_message=None):
        async with websockets.connect(self.url, subprotocols=[SUBPROTOCOL], max_size=None,
                                      open_timeout=10) as ws:
            self.ws = ws
            receiver = asyncio.ensure_future(self._receive(ws, on_message))
            stopper = asyncio.ensure_future(self.stop.wait())
            done, _ = await asyncio.wait({receiver, stopper}, return_when=asyncio.FIRST_COMPLETED)
            for task in (receiver, stopper):
                if task not in done:
                    task.cancel()
            if receiver in done and receiver.exception() is None:
                self.closed_by_server = True

    async def send(self, obj):
        await self.ws.send(json.dumps(obj))

    async def _receive(self, ws, on_message):
        try:
            async for raw in ws:
                if isinstance(raw, str):
                    await self._text(ws, json.loads(raw))
                    continue
                self.bytes += len(raw)
                op = raw[0]
                if op == 2:
                    (self.time_ns,) = struct.unpack_from("<Q", raw, 1)
                elif op == 1:
                    sub, log_time = struct.unpack_from("<IQ", raw, 1)
                    channel = self.channels[self._subs[sub]]
                    payload = raw[13:].decode("utf-8")
                    decoded = json.loads(payload)
                    if self.validate:
                        try:
                            self.validators[channel["id"]].validate(decoded)
                        except jsonschema.ValidationError as e:
                            self.invalid.append((channel["topic"], e.message))
                    self.messages.append(Received(channel["topic"], log_time, payload))
                    if channel["topic"] == "/playback":
                        self.playback = decoded
                    if on_message is not None:
                        on_message(channel["topic"], decoded)
        except websockets.ConnectionClosed:
            pass

    async def _text(self, ws, msg):
        if msg["op"] == "serverInfo":
            self.server_info = msg
        elif msg["op"] == "advertise":
            subscriptions = []
            for ch in msg["channels"]:
                self.channels[ch["id"]] = ch
                assert ch["encoding"] == "json" and ch["schemaEncoding"] == "jsonschema", ch
                schema = json.loads(ch["schema"])
                self.validators[ch["id"]] = jsonschema.Draft7Validator(schema)
                if self.topics is None or ch["topic"] in self.topics:
                    sub = len(self._subs) + 1
                    self._subs[sub] = ch["id"]
                    subscriptions.append({"id": sub, "channelId": ch["id"]})
            await ws.send(json.dumps({"op": "subscribe", "subscriptions": subscriptions}))
        elif msg["op"] == "status":
            self.statuses.append(msg)

    def by_topic(self):
        out = {}
        for m in self.messages:
            out.setdefault(m.topic, []).append(m)
        return out
