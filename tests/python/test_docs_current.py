"""The documents say what the code does now (the checks: docs_claims.py).

Run on other files: /usr/bin/python3 tests/python/test_docs_current.py FILE.md...
Run the test: /usr/bin/python3 -m unittest tests/python/test_docs_current.py
"""

import os
import re
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from docs_claims import (FLAG_RE, LINK_RE, Markdown, auvsim_binary, check, cli,  # noqa: E402
                         code_commands, code_roles, code_topics, documents, known_keys,
                         process_flags, read, rel, sources)


class DocsCurrentTest(unittest.TestCase):
    def test_documents_say_what_the_code_does(self):
        problems = check(documents())
        self.assertEqual(problems, [], "stale documentation:\n" + "\n".join(problems))

    def test_the_code_is_read(self):
        # The parsers find what the checks compare with: a change of the code's layout must not
        # make every claim pass by finding nothing.
        self.assertIn("--startup-timeout", cli().all_flags())
        self.assertIn("--id", process_flags("auv_agent"))
        self.assertTrue({"position_tx", "position_rx", "truth", "medium_stats"} <= code_topics())
        self.assertEqual(code_roles()["agent"], ({"position_tx", "truth"}, {"position_rx"}))
        self.assertTrue({"medium", "mac", "transmitters", "fix_blend_s", "law"} <= known_keys())

    def test_every_key_of_the_shipped_files_is_known(self):
        # The key list is the readers': every key of every shipped scenario and profile is in it,
        # and so is every key of a resolved scenario (every default written out) when there is a
        # binary.
        files = sources("deploy/scenarios/*.yaml", "deploy/profiles/*.yaml",
                        "deploy/vehicles/*.yaml")
        texts = [(rel(p), read(p)) for p in files]
        binary = auvsim_binary()
        if binary:
            for p in sources("deploy/scenarios/*.yaml"):
                out = subprocess.run([binary, "sim", p, "--dump-scenario"], capture_output=True,
                                     text=True, timeout=60)
                self.assertEqual(out.returncode, 0, out.stderr)
                texts.append((rel(p) + " (resolved)", out.stdout))
        missing = []
        for name, text in texts:
            for m in re.finditer(r"^[\s-]*([A-Za-z_][A-Za-z0-9_]*)\s*:", text, re.MULTILINE):
                if m.group(1) not in known_keys():
                    missing.append(f"{name}: {m.group(1)}")
        self.assertEqual(missing, [])

    def test_counts(self):
        # Enough claims are found for the checks to mean something.
        docs = [Markdown(p) for p in documents()]
        flags = sum(len(FLAG_RE.findall(" ".join(w))) for d in docs for _, w in code_commands(d))
        self.assertGreater(flags, 50)
        key_rows = sum(len(rows) for d in docs for h, rows in d.tables()
                       if any(re.search(r"\bkeys?\b", c.lower()) for c in h))
        self.assertGreater(key_rows, 20)
        links = sum(len(LINK_RE.findall(d.prose)) for d in docs)
        self.assertGreater(links, 20)

    def test_stale_claims_are_reported(self):
        # A document with one stale claim of each kind: each is reported with file and line.
        stale = """# Stale

```
auvsim run SCENARIO [--time-scale X] [--no-such-flag]
```

Start with `auvsim sim SCENARIO --also-gone` or `run --event-log --gone-too`; `--never-was`.

| topic | writer -> readers |
| --- | --- |
| `position_tx` | agent -> emulator |
| `no_such_topic` | agent -> monitor |
| `link_stats` | monitor -> emulator |

| role | publishes | subscribes |
| --- | --- | --- |
| `formation_monitor` | `truth` | `link_stats` |

The topics: topic names `position_tx`, `truth`.

| key | meaning |
| --- | --- |
| `medium.mode` | fine |
| `medium.no_such_key` | gone |
| `navigation: {model: truth, drift_gone: 1}` | gone |

See [the design](no_such_dir/design.md), [here](#stale), [there](#no-such-heading).
"""
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "stale.md")
            with open(path, "w", encoding="utf-8") as f:
                f.write(stale)
            problems = [p.split(":", 1)[1] for p in check([path])]
        text = "\n".join(problems)
        expected = [
            "4: --no-such-flag: not an option of auvsim run",
            "7: --also-gone: not an option of auvsim sim",
            "7: --gone-too: not an option of auvsim run",
            "7: --never-was: not an option of any command of the project",
            "12: topic `no_such_topic`",
            "13: `link_stats` written by formation_monitor",
            "13: `link_stats` read by link_emulator",
            "17: `formation_monitor` publishes ['truth'] here",
            "17: `formation_monitor` subscribes ['link_stats'] here",
            "19: the topic names leave out `medium_stats`",
            "24: key `no_such_key`",
            "25: key `drift_gone`",
            "27: link no_such_dir/design.md: no such file",
            "27: link #no-such-heading: no such heading",
        ]
        for e in expected:
            self.assertTrue(any(p.startswith(e) for p in problems), f"{e!r} not in:\n{text}")
        # Nothing true is reported: the time scale, position_tx, medium.mode, model, #stale.
        for fine in ("--time-scale", "--event-log", "`position_tx` written", "`mode`", "`model`",
                     "#stale"):
            self.assertNotIn(fine, text)


if __name__ == "__main__":
    if len(sys.argv) > 1 and not sys.argv[1].startswith("-"):
        found = check([os.path.abspath(p) for p in sys.argv[1:]])
        print("\n".join(found) if found else "no stale item")
        sys.exit(1 if found else 0)
    unittest.main()
