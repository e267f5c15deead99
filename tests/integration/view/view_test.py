"""The live view end to end, on one real `auvsim run` of prism_forward with --view (on the shared
medium medium_tdma_evologics, with --event-log, so that frames exist too):

* a headless Chromium (Debian's chromium) loads the page over the DevTools protocol, and the
  positions it shows (its hidden table #positions) equal recording.sqlite at the same sim time;
* a client the project did not write (python3-websockets, foxglove_client.py) lists the
  channels, subscribes to all, and every message validates against its channel's advertised
  JSON Schema (python3-jsonschema);
* hostile clients during the run (50 connections at once, one that never reads, garbage frames
  and ops, a 100 MB frame) are refused or bounded, the good clients go on, the run completes,
  and the monitor's resident memory stays bounded;
* a link change (`auvsim link set --noise-offset-db`) and a killed agent (SIGKILL to vehicle
  6, a leaf, at t = 16 s) show as events: link_command, and vehicle_silent for vehicle 6;
* `auvsim view RUN_DIR` then replays the recording: the same messages as the live run, and
  its own play / pause / seek;
* bad input (RUN_DIR, port, a port in use) exits 2 with a message.

Skipped with a message where chromium, python3-websockets or python3-jsonschema is missing
(deploy/setup.sh installs them). Run: /usr/bin/python3 -m unittest -v view_test (from this
folder), AUVSIM_BIN and AUVSIM_SOURCE_DIR set (ctest sets them).
"""

import asyncio
import base64
import json
import os
import re
import shutil
import signal
import socket
import sqlite3
import subprocess
import tempfile
import time
import unittest
import urllib.request

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.environ.get("AUVSIM_SOURCE_DIR", os.path.normpath(os.path.join(HERE, "..", "..", "..")))
AUVSIM = os.environ.get("AUVSIM_BIN", os.path.join(ROOT, "build", "bin", "auvsim"))
SCENARIO = os.path.join(ROOT, "deploy", "scenarios", "prism_forward.yaml")
DURATION_S = 24.0          # sim s (real time): long enough for every check, short for CI
MAX_CLIENTS = 16           # view/server.hpp ServerOptions::max_clients
RSS_BOUND_KB = 200 * 1024  # the monitor's resident memory must stay below this (measured: docs/view/README.md)
POSITION_TOLERANCE_M = 1e-9  # the page shows the recorded doubles; only text formatting between

try:
    import jsonschema  # noqa: F401
    import websockets
    import hostile_clients
    import procs
    from foxglove_client import FoxgloveClient
    MISSING = None
except ImportError as e:  # pragma: no cover
    MISSING = str(e)
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


class Cdp:
    """The DevTools protocol of one page target, over python3-websockets."""

    def __init__(self, ws):
        self.ws = ws
        self.next_id = 0

    async def call(self, method, **params):
        self.next_id += 1
        await self.ws.send(json.dumps({"id": self.next_id, "method": method, "params": params}))
        while True:
            msg = json.loads(await asyncio.wait_for(self.ws.recv(), 30))
            if msg.get("id") == self.next_id:
                if "error" in msg:
                    raise RuntimeError("%s: %s" % (method, msg["error"]))
                return msg["result"]

    async def evaluate(self, expression):
        r = await self.call("Runtime.evaluate", expression=expression, returnByValue=True)
        return r["result"].get("value")


PAGE_STATE = """(() => {
  const t = document.getElementById('positions');
  return JSON.stringify({
    sim_time: t.dataset.simTime, count: t.dataset.count,
    rows: [...t.tBodies[0].rows].map(r => ({id: r.dataset.id, x: r.dataset.x, y: r.dataset.y,
                                             z: r.dataset.z})),
    conn: document.getElementById('conn').textContent,
    status: document.getElementById('status').textContent,
    events: document.getElementById('events').tBodies[0].rows.length,
    note: document.getElementById('medium-note').textContent});
})()"""


@unittest.skipIf(MISSING is not None, "python3-websockets / python3-jsonschema missing: %s" % MISSING)
@unittest.skipIf(CHROMIUM is None, "chromium missing (deploy/setup.sh installs it)")
class RunViewTest(unittest.TestCase):
    live = None
    replay = None

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="auvsim_view_test_")
        cls.run_dir = os.path.join(cls.tmp, "run")
        t0 = time.monotonic()
        cls.live = asyncio.run(cls._live())
        t1 = time.monotonic()
        cls.replay = asyncio.run(cls._replay())
        t2 = time.monotonic()
        numbers = {"live_s": round(t1 - t0, 1), "replay_s": round(t2 - t1, 1)}
        numbers.update(cls.live["numbers"])
        print("\nVIEW_TEST_NUMBERS " + json.dumps(numbers), flush=True)

    @classmethod
    def tearDownClass(cls):
        if not os.environ.get("AUVSIM_VIEW_KEEP"):  # set it to keep the run directory
            shutil.rmtree(cls.tmp, ignore_errors=True)

    # --- the live run --------------------------------------------------------------------------

    @classmethod
    async def _live(cls):
        out = open(os.path.join(cls.tmp, "run.out"), "w")
        proc = await asyncio.create_subprocess_exec(
            AUVSIM, "run", SCENARIO, "--duration", str(DURATION_S), "--profile",
            "medium_tdma_evologics", "--event-log", "--insecure", "-q", "--out", cls.run_dir,
            "--view", "0", stdout=out, stderr=subprocess.STDOUT)
        info_path = os.path.join(cls.run_dir, "view.json")
        for _ in range(600):
            if os.path.exists(info_path) or proc.returncode is not None:
                break
            await asyncio.sleep(0.1)
        with open(info_path) as f:
            info = json.load(f)
        port = info["port"]
        ws_url = "ws://127.0.0.1:%d/" % port
        result = {"port": port, "numbers": {}}

        rss = []
        async def sample_rss():
            pid = None
            while proc.returncode is None:
                pid = pid or procs.monitor_pid(cls.run_dir)
                if pid and procs.rss_kb(pid):
                    rss.append(procs.rss_kb(pid))
                await asyncio.sleep(0.25)
        sampler = asyncio.ensure_future(sample_rss())

        good = FoxgloveClient(ws_url)
        good_task = asyncio.ensure_future(good.run())
        chrome, cdp_ws, cdp = await cls._chromium(port)
        while (good.time_ns or 0) < 5e9 and proc.returncode is None:
            await asyncio.sleep(0.1)

        # A link change, its command line started now: it discovers the emulator meanwhile.
        link = await asyncio.create_subprocess_exec(
            AUVSIM, "link", "set", "--run", cls.run_dir, "--noise-offset-db", "3", "--timeout",
            "15", stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        result["hostile"] = await cls._hostile(port, good)
        # The page, once the run is well under way: what it shows, and a screenshot.
        while (good.time_ns or 0) < 15e9 and proc.returncode is None:
            await asyncio.sleep(0.1)
        result["page"] = json.loads(await cdp.evaluate(PAGE_STATE))
        shot = await cdp.call("Page.captureScreenshot", format="png")
        png = os.path.join(cls.run_dir, "view.png")
        with open(png, "wb") as f:
            f.write(base64.b64decode(shot["data"]))
        if os.environ.get("AUVSIM_VIEW_SCREENSHOT"):
            shutil.copy(png, os.environ["AUVSIM_VIEW_SCREENSHOT"])
        # A process death, for the events.
        while (good.time_ns or 0) < 16e9 and proc.returncode is None:
            await asyncio.sleep(0.1)
        victim = procs.process_pid(cls.run_dir, "auv_agent", ("--id", "6"))
        result["killed"] = victim
        result["killed_at"] = (good.time_ns or 0) / 1e9
        if victim:
            os.kill(victim, signal.SIGKILL)
        result["link_set"] = (await link.communicate())[0].decode()
        result["link_set_rc"] = link.returncode

        result["rc"] = await asyncio.wait_for(proc.wait(), DURATION_S + 90)
        out.close()
        await asyncio.wait_for(good_task, 15)
        result["good"] = good
        await cdp_ws.close()
        chrome.terminate()
        await chrome.wait()
        sampler.cancel()
        result["rss_kb"] = rss
        result["numbers"].update({"monitor_rss_max_mb": round(max(rss) / 1024, 1) if rss else None,
                                  "monitor_rss_first_mb": round(rss[0] / 1024, 1) if rss else None,
                                  "good_client_messages": len(good.messages)})
        return result

    @classmethod
    async def _chromium(cls, port):
        profile = os.path.join(cls.tmp, "chromium")
        chrome = await asyncio.create_subprocess_exec(
            CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
            "--remote-debugging-port=0", "--user-data-dir=" + profile, "--window-size=1400,1300",
            "http://127.0.0.1:%d/" % port,
            stdout=subprocess.DEVNULL, stderr=open(os.path.join(cls.tmp, "chromium.log"), "w"))
        active = os.path.join(profile, "DevToolsActivePort")
        for _ in range(300):
            if os.path.exists(active) and os.path.getsize(active) > 0:
                break
            await asyncio.sleep(0.1)
        with open(active) as f:
            devtools = int(f.readline())
        targets = []
        for _ in range(100):
            with urllib.request.urlopen("http://127.0.0.1:%d/json/list" % devtools) as r:
                targets = [t for t in json.load(r) if t["type"] == "page"]
            if targets:
                break
            await asyncio.sleep(0.1)
        ws = await websockets.connect(targets[0]["webSocketDebuggerUrl"], max_size=None)
        return chrome, ws, Cdp(ws)

    @classmethod
    async def _hostile(cls, port, good):
        return await hostile_clients.attack(port, good)

    # --- the replay ----------------------------------------------------------------------------

    @classmethod
    async def _replay(cls):
        proc = await asyncio.create_subprocess_exec(
            AUVSIM, "view", cls.run_dir, "--port", "0", "--speed", "20",
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        port = None
        lines = []
        while port is None:
            line = (await asyncio.wait_for(proc.stdout.readline(), 30)).decode()
            lines.append(line)
            if not line:
                raise AssertionError("auvsim view ended: " + "".join(lines))
            m = re.search(r"ws://127\.0\.0\.1:(\d+)", line)
            port = int(m.group(1)) if m else None
        url = "ws://127.0.0.1:%d/" % port
        whole = FoxgloveClient(url)
        task = asyncio.ensure_future(whole.run())
        end = time.monotonic() + 60
        while not (whole.playback and whole.playback["ended"]) and time.monotonic() < end:
            await asyncio.sleep(0.1)
        await asyncio.sleep(0.3)
        whole.stop.set()
        await task
        # A second client plays its own copy: pause, seek.
        own = FoxgloveClient(url, topics={"/playback", "/vehicles"})
        own_task = asyncio.ensure_future(own.run())
        while own.playback is None:
            await asyncio.sleep(0.05)
        await own.send({"op": "auvsim.playback", "action": "pause"})
        await asyncio.sleep(0.6)
        paused = dict(own.playback)
        await own.send({"op": "auvsim.playback", "action": "seek", "t": 10.0})
        await asyncio.sleep(0.6)
        seeked = dict(own.playback)
        await own.send({"op": "auvsim.playback", "action": "rewind"})
        await asyncio.sleep(0.3)
        own.stop.set()
        await own_task
        proc.send_signal(signal.SIGINT)
        rc = await asyncio.wait_for(proc.wait(), 15)
        return {"client": whole, "rc": rc, "paused": paused, "seeked": seeked,
                "own_statuses": own.statuses}

    # --- the checks ----------------------------------------------------------------------------

    def test_the_run_goes_on_and_its_recording_has_nothing_of_the_view(self):
        # Exit 1 and one problem: the agent the test killed; everything else ran to the end.
        with open(os.path.join(self.tmp, "run.out")) as f:
            self.assertEqual(self.live["rc"], 1, f.read())
        with open(os.path.join(self.run_dir, "summary.json")) as f:
            summary = json.load(f)
        problems = summary["launcher"]["problems"]
        self.assertEqual(len(problems), 1, problems)
        self.assertIn("auv_agent[6]", problems[0])
        self.assertIn("killed by signal 9", problems[0])
        ended = {p["name"]: p["status"] for p in summary["processes"]}
        self.assertEqual([n for n, s in ended.items() if s != "exited with status 0"],
                         ["auv_agent[6]"], ended)
        db = sqlite3.connect(os.path.join(self.run_dir, "recording.sqlite"))
        tables = {r[0] for r in db.execute("SELECT name FROM sqlite_master WHERE type='table'")}
        self.assertEqual(tables, {"truth", "link_stats", "link_events", "events", "medium", "meta"})
        kinds = {r[0] for r in db.execute("SELECT DISTINCT kind FROM events")}
        self.assertFalse(kinds & {"vehicle_silent", "vehicle_resumed"}, kinds)
        self.assertFalse([k for (k,) in db.execute("SELECT key FROM meta") if "view" in k])

    def test_the_page_shows_the_recorded_positions(self):
        page = self.live["page"]
        self.assertEqual(page["conn"], "connected")
        self.assertEqual(int(page["count"]), 6, page)
        t = float(page["sim_time"])
        self.assertGreater(t, 10.0)
        db = sqlite3.connect(os.path.join(self.run_dir, "recording.sqlite"))
        recorded = {row[0]: row[1:] for row in db.execute(
            "SELECT id, x, y, z FROM truth WHERE abs(t - ?) < 1e-9", (t,))}
        self.assertEqual(sorted(recorded), [1, 2, 3, 4, 5, 6])
        for row in page["rows"]:
            x, y, z = recorded[int(row["id"])]
            for shown, rec in ((row["x"], x), (row["y"], y), (row["z"], z)):
                self.assertLessEqual(abs(float(shown) - rec), POSITION_TOLERANCE_M, row)
        self.assertGreater(page["events"], 0)
        self.assertEqual(page["note"], "")  # frames were drawn
        self.assertIn("prism_forward", page["status"])
        self.assertTrue(os.path.getsize(os.path.join(self.run_dir, "view.png")) > 10000)

    def test_an_independent_client_decodes_every_channel_by_its_schema(self):
        good = self.live["good"]
        self.assertTrue(good.closed_by_server)  # the run ended, the server said goodbye
        self.assertEqual(good.server_info["metadata"]["mode"], "live")
        topics = {ch["topic"]: ch["schemaName"] for ch in good.channels.values()}
        self.assertEqual(topics["/poses/true"], "foxglove.PosesInFrame")
        self.assertEqual(topics["/scene"], "foxglove.SceneUpdate")
        self.assertEqual(topics["/events"], "foxglove.Log")
        self.assertEqual(topics["/tf"], "foxglove.FrameTransforms")
        self.assertEqual(good.invalid, [])
        counts = {t: len(m) for t, m in good.by_topic().items()}
        for topic in ("/status", "/vehicles", "/poses/true", "/poses/estimate", "/poses/desired",
                      "/scene", "/tf", "/formation/pairs", "/links", "/medium/frames",
                      "/medium/stats", "/events"):
            self.assertGreater(counts.get(topic, 0), 0, (topic, counts))
        events = [m.payload for m in good.by_topic()["/events"]]
        self.assertEqual(len(events), len(set(events)), events)  # history and news, each once
        # A frame carries its sender, time on the air and every other node's outcome.
        frame_msg = json.loads(good.by_topic()["/medium/frames"][0].payload)
        self.assertEqual(len(frame_msg["receivers"]), 5)
        self.assertGreater(frame_msg["airtime_s"], 0.0)

    def test_hostile_clients_are_refused_or_bounded_and_the_run_goes_on(self):
        h = self.live["hostile"]
        accepted = h["fifty"].get("accepted", 0)
        refused = h["fifty"].get("refused 503", 0)
        self.assertEqual(accepted + refused, 50, h["fifty"])
        self.assertLessEqual(accepted, MAX_CLIENTS - 2)  # the good client and the page stay
        self.assertGreater(refused, 0)
        self.assertTrue(h["never_reads_head"].startswith("HTTP/1.1 101"))
        self.assertEqual(h["garbage_statuses"], [2, 2, 2, 2])
        self.assertTrue(h["garbage_closed"])
        self.assertTrue(h["big_closed"])
        self.assertLess(h["big_sent_mb"], 100)  # refused on its header, not read to the end
        self.assertGreater(h["good_during"], 20)
        self.assertTrue(self.live["rss_kb"])
        self.assertLess(max(self.live["rss_kb"]), RSS_BOUND_KB)
        log = open(os.path.join(self.run_dir, "logs", "formation_monitor.log")).read()
        self.assertIn("too many clients", log)
        self.assertIn("unknown op 'frobnicate' refused", log)

    def test_a_link_change_and_a_killed_agent_are_events(self):
        self.assertEqual(self.live["link_set_rc"], 0, self.live["link_set"])
        self.assertIsNotNone(self.live["killed"])
        events = [json.loads(m.payload) for m in self.live["good"].by_topic()["/events"]]
        kinds = [e["name"] for e in events]
        self.assertIn("link_command", kinds)
        silent = [e for e in events if e["name"] == "vehicle_silent"]
        self.assertEqual(len(silent), 1, kinds)
        self.assertIn("vehicle 6", silent[0]["message"])
        self.assertEqual(silent[0]["level"], 3)
        # 2 s (silence_s) after its last truth, which came at most 0.3 s before the kill (the
        # view's time, the newest tick out, lags the agents by the tick's wait), + a tick.
        t_silent = silent[0]["timestamp"]["sec"] + silent[0]["timestamp"]["nsec"] / 1e9
        self.assertGreater(t_silent, self.live["killed_at"] + 2.0 - 0.3)
        self.assertLess(t_silent, self.live["killed_at"] + 2.0 + 1.0)
        last_status = json.loads(self.live["good"].by_topic()["/status"][-1].payload)
        self.assertEqual(last_status["silent"], [6])
        self.assertEqual(last_status["reporting"], 5)

    def test_the_replay_gives_the_live_messages(self):
        live = self.live["good"].by_topic()
        replay = self.replay["client"].by_topic()
        self.assertEqual(self.replay["client"].server_info["metadata"]["mode"], "replay")
        self.assertEqual(self.replay["client"].invalid, [])
        compared = 0
        # /medium/stats is the exception: the recording keeps only the newest medium report.
        for topic, messages in live.items():
            if topic == "/medium/stats":
                continue
            replayed = {(m.log_time, m.payload) for m in replay.get(topic, [])}
            missing = [m for m in messages if (m.log_time, m.payload) not in replayed]
            self.assertEqual([m.payload for m in missing[:2]], [],
                             "%s: %d of %d live messages not in the replay"
                             % (topic, len(missing), len(messages)))
            compared += len(messages)
        self.assertGreater(compared, 1000)
        self.assertEqual(self.replay["rc"], 0)

    def test_a_replay_client_pauses_and_seeks_its_own_playback(self):
        self.assertFalse(self.replay["paused"]["playing"])
        self.assertAlmostEqual(self.replay["seeked"]["t"], 10.0, places=6)
        self.assertFalse(self.replay["seeked"]["playing"])
        messages = [s["message"] for s in self.replay["own_statuses"]]
        self.assertTrue(any("unknown action 'rewind'" in m for m in messages), messages)

    def test_bad_input_exits_2_with_a_message(self):
        def run(*args):
            r = subprocess.run([AUVSIM, *args], capture_output=True, text=True, timeout=30)
            return r.returncode, r.stdout + r.stderr
        rc, text = run("view", os.path.join(self.tmp, "no_such_run"))
        self.assertEqual(rc, 2)
        self.assertIn("not a run directory", text)
        rc, text = run("view", self.tmp)
        self.assertEqual(rc, 2)
        self.assertIn("no recording.sqlite", text)
        rc, text = run("view", self.run_dir, "--port", "70000")
        self.assertEqual(rc, 2)
        self.assertIn("0..65535", text)
        rc, text = run("run", SCENARIO, "--view", "abc")
        self.assertEqual(rc, 2)
        self.assertIn("0..65535", text)
        with socket.socket() as busy:
            busy.bind(("127.0.0.1", 0))
            busy.listen(1)
            rc, text = run("view", self.run_dir, "--port", str(busy.getsockname()[1]))
        self.assertEqual(rc, 2)
        self.assertIn("cannot listen", text)
        rc, text = run("view", self.run_dir, "--address", "example.com")
        self.assertEqual(rc, 2)
        self.assertIn("not an IP address", text)


if __name__ == "__main__":
    unittest.main()
