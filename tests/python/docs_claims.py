"""The documents say what the code does now.

README.md and every docs/**/*.md are read for four kinds of claim, each checked against the code:

* flags of `auvsim` commands, in fenced code blocks (a line that starts `auvsim SUB ...`, with
  its synopsis continuation lines) and in backticked spans (`auvsim run --event-log`,
  `run --event-log`, or a bare `--insecure`): each must be an option of that subcommand in
  `auvsim SUB --help` of the build's binary (AUVSIM_BIN, which ctest sets), or, without a
  binary, of some subcommand in tools/*.cpp (CLI11's add_option / add_flag). Flags of the run
  processes (auv_agent, link_emulator, formation_monitor) and benchmarks are looked up in their
  sources, flags of deploy/*.sh scripts in the script;
* topic publishers: a table with a `topic` column names topics of idl/bridge/topics.hpp; a
  `writer -> readers` column names writers and readers whose permissions
  (runtime/security.hpp) publish and subscribe that topic; a role table (`role | publishes |
  subscribes`) equals the permissions; a list after "topic names" names every topic;
* keys: a table whose header says `key` names keys (`medium.mode`, `east_*`,
  `navigation: {model: ...}`) that the strict YAML readers (common/, launcher/run_hosts.cpp) ask
  for;
* relative links: every `[text](target)` target exists, and a `#anchor` is a heading there.

Every stale item is reported with file and line. The checks are here; their tests, and the
command that runs them on other files, are in test_docs_current.py.
"""

import functools
import glob
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir,
                                     os.pardir))


def read(path):
    with open(path, encoding="utf-8", errors="replace") as f:
        return f.read()


def rel(path):
    return os.path.relpath(path, ROOT)


def documents():
    """README.md and docs/**/*.md, in a fixed order."""
    docs = sorted(glob.glob(os.path.join(ROOT, "docs", "**", "*.md"), recursive=True))
    return [os.path.join(ROOT, "README.md")] + docs


# --- Markdown ----------------------------------------------------------------------------------

FENCE_RE = re.compile(r"^\s*(```|~~~)")


class Markdown:
    """A document split into fenced code lines and prose (code blocks blanked out)."""

    def __init__(self, path):
        self.path = path
        self.text = read(path)
        self.code_lines = []  # (line number, text) inside fenced blocks
        prose = []
        in_code = False
        for n, line in enumerate(self.text.split("\n"), start=1):
            if FENCE_RE.match(line):
                in_code = not in_code
                prose.append("")
            elif in_code:
                self.code_lines.append((n, line))
                prose.append("")
            else:
                prose.append(line)
        self.prose = "\n".join(prose)

    def line_of(self, offset):
        return self.prose.count("\n", 0, offset) + 1

    def spans(self):
        """(line, text) of every backticked span of the prose (a span may wrap a line)."""
        for m in re.finditer(r"`([^`]+?)`", self.prose):
            if "\n\n" not in m.group(1):
                yield self.line_of(m.start()), m.group(1).replace("\n", " ")

    def tables(self):
        """Each table as (header cells, [(line, cells)])."""
        lines = self.prose.split("\n")
        i = 0
        while i + 1 < len(lines):
            if lines[i].lstrip().startswith("|") and re.match(r"^\s*\|[\s:|-]+\|\s*$",
                                                               lines[i + 1]):
                header = split_row(lines[i])
                rows = []
                j = i + 2
                while j < len(lines) and lines[j].lstrip().startswith("|"):
                    rows.append((j + 1, split_row(lines[j])))
                    j += 1
                yield header, rows
                i = j
            else:
                i += 1


def split_row(line):
    cells = re.split(r"(?<!\\)\|", line.strip())
    if cells and cells[0] == "":
        cells = cells[1:]
    if cells and cells[-1] == "":
        cells = cells[:-1]
    return [c.strip().replace("\\|", "|") for c in cells]


def ticked(cell):
    return re.findall(r"`([^`]+)`", cell)


# --- Command line: what the code declares ---------------------------------------------------------

OPTION_DECL_RE = re.compile(
    r"(?:add_(?:option|flag)(?:_function\s*<[^;]*?>)?|set_version_flag)\s*\(\s*\"([^\"]+)\"")
FLAG_RE = re.compile(r"(?<![\w-])--[a-z](?:[a-z0-9]|-(?=[a-z0-9]))*+(?![\w>-])")


def declared_flags(paths):
    """Long option names declared with CLI11 in these source files."""
    flags = set()
    for path in paths:
        for m in OPTION_DECL_RE.finditer(read(path)):
            for name in m.group(1).split(","):
                name = re.sub(r"\{.*\}$", "", name.strip())
                if name.startswith("--"):
                    flags.add(name)
    return flags


def sources(*patterns):
    found = []
    for p in patterns:
        found += glob.glob(os.path.join(ROOT, p), recursive=True)
    return sorted(found)


def top_level_subcommands_in_sources():
    text = "".join(read(p) for p in sources("tools/*.cpp"))
    return set(re.findall(r"\bapp\.add_subcommand\(\s*\"(\w+)\"", text))


def parse_help(text):
    """(long flags, subcommand names) of a CLI11 --help text."""
    flags, subs, section = set(), [], None
    for line in text.splitlines():
        if re.match(r"^\S.*:$", line):
            section = line[:-1]
            continue
        m = re.match(r"^  (\S+)", line)
        if not m:
            continue
        if section == "Options":
            for name in m.group(1).split(","):
                name = re.sub(r"\{.*\}$", "", name)
                if name.startswith("--"):
                    flags.add(name)
        elif section == "Subcommands":
            subs.append(m.group(1))
    return flags, subs


class Cli:
    """The auvsim command tree: {("run",): flags, ("link", "set"): flags, ...}."""

    def __init__(self, binary=None):
        self.binary = binary
        self.tree = {}
        if binary:
            top_flags, subs = self._help(())
            self.tree[()] = top_flags
            for name in sorted(set(subs) | top_level_subcommands_in_sources()):
                self._walk((name,))
        else:  # every subcommand name and every flag of tools/*.cpp, not which has which
            self.tree[()] = declared_flags(sources("tools/*.cpp"))
            text = "".join(read(p) for p in sources("tools/*.cpp"))
            self.names = set(re.findall(r"add_subcommand\(\s*\"(\w+)\"", text))

    def _help(self, path):
        out = subprocess.run([self.binary, *path, "--help"], capture_output=True, text=True,
                             timeout=60)
        return parse_help(out.stdout)

    def _walk(self, path):
        flags, subs = self._help(path)
        self.tree[path] = flags
        for name in subs:
            self._walk(path + (name,))

    def all_flags(self):
        return set().union(*self.tree.values())

    def resolve(self, words):
        """The longest subcommand path that `words` start with."""
        path = ()
        for w in words:
            if path + (w,) in self.tree if self.binary else w in self.names:
                path += (w,)
            else:
                break
        return path

    def is_subcommand(self, word):
        """True for a top-level subcommand name (`run` in a span `run --event-log`)."""
        if self.binary:
            return (word,) in self.tree
        return word in top_level_subcommands_in_sources()

    def flags_of(self, path):
        """Options of `path` (a group such as `link`: of every command under it)."""
        if not self.binary:
            return self.tree[()]
        found = set()
        for p, flags in self.tree.items():
            if p[:len(path)] == path and (p == path or len(path) > 0):
                found |= flags
        return found


def auvsim_binary():
    for candidate in (os.environ.get("AUVSIM_BIN"),
                      os.path.join(ROOT, "build", "bin", "auvsim")):
        if candidate and os.access(candidate, os.X_OK):
            return candidate
    return None


@functools.lru_cache(maxsize=None)
def cli():
    return Cli(auvsim_binary())


# Programs of the project besides auvsim, and where their options are declared.
PROCESS_SOURCES = {
    "auv_agent": ["agents/*.cpp", "runtime/process_cli.*"],
    "link_emulator": ["link_emulator/*.cpp", "runtime/process_cli.*"],
    "formation_monitor": ["monitor/*.cpp", "runtime/process_cli.*"],
    "relay_latency": ["bench/relay_latency.cpp"],
    "dds_floor": ["bench/dds_floor.cpp"],
}


@functools.lru_cache(maxsize=None)
def process_flags(name):
    return declared_flags(sources(*PROCESS_SOURCES[name]))


@functools.lru_cache(maxsize=None)
def any_project_flag():
    """Every long flag some program of the project declares (for a bare `--flag`)."""
    flags = cli().all_flags() | declared_flags(sources("tools/*.cpp"))
    for name in PROCESS_SOURCES:
        flags |= process_flags(name)
    for script in sources("deploy/**/*.sh"):
        flags |= set(FLAG_RE.findall(read(script)))
    return flags


# --- Command line: what the documents claim -------------------------------------------------------

def program_of(token):
    """'auvsim', a process name, 'script:<path>' for a deploy script, or None."""
    base = os.path.basename(token)
    if base == "auvsim":
        return "auvsim"
    if base in PROCESS_SOURCES:
        return base
    if base.endswith(".sh") and "deploy/" in token:
        path = token[2:] if token.startswith("./") else token
        return "script:" + path
    return None


def commands(words):
    """(program, subcommand path, flags) for each project command in `words`, split at each
    program name. Flags before any program name come back with program None."""
    found = []
    program, path, flags, sub_words = None, (), [], True
    for w in words:
        p = program_of(w)
        if p is not None:
            if program is not None or flags:
                found.append((program, path, flags))
            program, path, flags, sub_words = p, (), [], p == "auvsim"
            continue
        if program == "auvsim" and sub_words:
            candidate = cli().resolve(list(path) + [w])
            if len(candidate) > len(path):
                path = candidate
                continue
            sub_words = False
        flags += FLAG_RE.findall(w)
    if program is not None or flags:
        found.append((program, path, flags))
    return found


def words_of(text):
    text = re.sub(r"(?<!\S)#.*$", "", text)  # a shell comment
    return text.split()


def code_commands(doc):
    """(line, words) of each command line of the fenced blocks, synopsis continuations
    (an indented line starting with `[`, `(` or `--`) and `\\` continuations joined."""
    logical = []
    for n, line in doc.code_lines:
        stripped = line.strip()
        if logical and (logical[-1][1].endswith("\\") or
                        (line[:1].isspace() and stripped[:1] in "[(-")):
            logical[-1] = (logical[-1][0], logical[-1][1].rstrip("\\") + " " + stripped)
        else:
            logical.append((n, stripped))
    return [(n, words_of(text)) for n, text in logical]


def span_commands(doc):
    """(line, words) of each backticked span that names a flag."""
    for n, text in doc.spans():
        if FLAG_RE.search(text):
            yield n, text.split()


def check_flags(doc):
    problems = []
    c = cli()
    sources_of_claims = [(n, w, True) for n, w in code_commands(doc)]
    sources_of_claims += [(n, w, False) for n, w in span_commands(doc)]
    for n, words, in_code in sources_of_claims:
        # A span that starts with a subcommand name (`run --event-log`) is an auvsim command.
        if not in_code and words and c.is_subcommand(words[0]):
            words = ["auvsim"] + words
        for program, path, flags in commands(words):
            if not flags:
                continue
            if program == "auvsim":
                known = c.flags_of(path)
                what = "auvsim" + "".join(" " + p for p in path)
            elif program is None:
                if in_code:
                    continue  # another program's command line (ctest, idlc, ...)
                known = any_project_flag()
                what = "any command of the project"
            elif program.startswith("script:"):
                script = os.path.join(ROOT, program[len("script:"):])
                if not os.path.isfile(script):
                    problems.append(f"{rel(doc.path)}:{n}: {program[7:]}: no such script")
                    continue
                known = set(FLAG_RE.findall(read(script)))
                what = program[7:]
            else:
                known = process_flags(program)
                what = program
            for flag in flags:
                if flag not in known:
                    problems.append(f"{rel(doc.path)}:{n}: {flag}: not an option of {what}")
    return problems


# --- Topics -----------------------------------------------------------------------------------------

@functools.lru_cache(maxsize=None)
def code_topics():
    text = read(os.path.join(ROOT, "idl", "bridge", "topics.hpp"))
    return set(re.findall(r"kTopic\w+\[\]\s*=\s*\"(\w+)\"", text))


ROLE_RE = re.compile(r"\{\s*\"(\w+)\",\s*\{([^{}]*)\},\s*\{([^{}]*)\},\s*(nullptr|\"[^\"]*\"),"
                     r"\s*(nullptr|kOwnPartition|\"[^\"]*\")\s*\}")


@functools.lru_cache(maxsize=None)
def code_roles():
    """{role: (topics it may publish, topics it may subscribe)} from runtime/security.hpp."""
    text = read(os.path.join(ROOT, "runtime", "security.hpp"))
    roles = {}
    for m in ROLE_RE.finditer(text):
        pub = set(re.findall(r"\"([^\"]+)\"", m.group(2)))
        sub = set(re.findall(r"\"([^\"]+)\"", m.group(3)))
        if m.group(4) != "nullptr":
            pub.add("position_rx")
        if m.group(5) != "nullptr":
            sub.add("position_rx")
        roles[m.group(1)] = (pub, sub)
    return roles


# Names in a `writer -> readers` cell and the role whose permissions they run with.
PROCESS_ROLES = [(r"\bagents?\b", "agent"), (r"\bemulator\b", "link_emulator"),
                 (r"\bmonitor\b", "formation_monitor"), (r"\boperator\b", "operator"),
                 (r"`auvsim link", "operator"), (r"\blauncher\b", "operator")]


def roles_named(cell):
    return sorted({role for pattern, role in PROCESS_ROLES if re.search(pattern, cell)})


def role_topics(cell):
    """The topics a `publishes` / `subscribes` cell names ('nothing': none, 'every topic': *)."""
    if re.search(r"\bevery topic\b", cell):
        return {"*"}
    return set(t for t in ticked(cell) if re.fullmatch(r"\w+", t))


def check_topics(doc, require_all_in_topic_table=False):
    problems = []
    where = rel(doc.path)
    topics = code_topics()
    roles = code_roles()
    listed = set()
    for header, rows in doc.tables():
        lower = [h.lower() for h in header]
        topic_col = next((i for i, h in enumerate(lower) if h == "topic"), None)
        wr_col = next((i for i, h in enumerate(lower) if "writer" in h and "reader" in h), None)
        if topic_col is not None:
            for n, cells in rows:
                if topic_col >= len(cells):
                    continue
                names = ticked(cells[topic_col])
                if not names:
                    continue
                topic = names[0]
                if not re.fullmatch(r"\w+", topic):
                    continue  # not a DDS topic name (the live view's channels: /status, ...)
                listed.add(topic)
                if topic not in topics:
                    problems.append(f"{where}:{n}: topic `{topic}`: not a topic of "
                                    "idl/bridge/topics.hpp")
                    continue
                if wr_col is None or wr_col >= len(cells):
                    continue
                writers, _, readers = cells[wr_col].partition("->")
                for role in roles_named(writers):
                    if role in roles and topic not in roles[role][0]:
                        problems.append(f"{where}:{n}: `{topic}` written by {role}: its "
                                        "permissions (runtime/security.hpp) do not publish it")
                for role in roles_named(readers):
                    if role in roles and topic not in roles[role][1] and \
                            "*" not in roles[role][1]:
                        problems.append(f"{where}:{n}: `{topic}` read by {role}: its "
                                        "permissions (runtime/security.hpp) do not subscribe it")
        if "role" in lower and "publishes" in lower and "subscribes" in lower:
            r_col, p_col, s_col = lower.index("role"), lower.index("publishes"), \
                lower.index("subscribes")
            for n, cells in rows:
                if max(r_col, p_col, s_col) >= len(cells) or not ticked(cells[r_col]):
                    continue
                name = ticked(cells[r_col])[0]
                role = "agent" if name.startswith("agent") else name
                if role not in roles:
                    problems.append(f"{where}:{n}: role `{name}`: not a role of "
                                    "runtime/security.hpp")
                    continue
                for col, k, verb in ((p_col, 0, "publishes"), (s_col, 1, "subscribes")):
                    doc_set, code_set = role_topics(cells[col]), roles[role][k]
                    if "*" in code_set:
                        code_set = {"*"}
                    for t in sorted(doc_set - topics - {"*"}):
                        problems.append(f"{where}:{n}: `{t}`: not a topic of "
                                        "idl/bridge/topics.hpp")
                    if doc_set != code_set:
                        problems.append(
                            f"{where}:{n}: `{name}` {verb} {sorted(doc_set) or 'nothing'} here, "
                            f"{sorted(code_set) or 'nothing'} in runtime/security.hpp")
    # "topic names `a`, `b`, ...": the whole list.
    for m in re.finditer(r"topic names?\s+((?:`\w+`,?\s*(?:and\s+)?)+)", doc.prose):
        named = set(re.findall(r"`(\w+)`", m.group(1)))
        n = doc.line_of(m.start())
        for t in sorted(named - topics):
            problems.append(f"{where}:{n}: topic `{t}`: not a topic of idl/bridge/topics.hpp")
        for t in sorted(topics - named):
            problems.append(f"{where}:{n}: the topic names leave out `{t}`")
    # "the `x` topic"
    for m in re.finditer(r"`(\w+)` topic\b", doc.prose):
        if m.group(1) not in topics:
            problems.append(f"{where}:{doc.line_of(m.start())}: topic `{m.group(1)}`: not a "
                            "topic of idl/bridge/topics.hpp")
    if require_all_in_topic_table:
        for t in sorted(topics - listed):
            problems.append(f"{where}: topic `{t}` (idl/bridge/topics.hpp) is in no topic table")
    return problems


# --- Keys -------------------------------------------------------------------------------------------

@functools.lru_cache(maxsize=None)
def reader_files():
    """The files of the strict YAML readers: those that read through MapView."""
    candidates = sources("common/**/*.cpp", "common/**/*.hpp", "tools/*.cpp")
    return [p for p in candidates if re.search(r"\bMapView\b|profile_reader\.hpp", read(p))
            and not p.endswith("yaml_reader.hpp")]


@functools.lru_cache(maxsize=None)
def known_keys():
    """Every identifier-like string literal of the readers: the keys they can ask for."""
    keys = set()
    for path in reader_files():
        keys |= set(re.findall(r"\"([A-Za-z_][A-Za-z0-9_]*)\"", read(path)))
    return keys


def key_components(span):
    """The key names a key cell's span claims: `a.b` -> [a, b]; `a: {b: ...}` -> [a, b]."""
    if ":" in span or "{" in span:
        return re.findall(r"([A-Za-z_][A-Za-z0-9_]*)\s*:", span)
    if re.fullmatch(r"[A-Za-z_*][A-Za-z0-9_.*]*", span):
        return [c for c in span.split(".") if c]
    return []


def key_known(name, keys):
    if name == "*":
        return True
    if "*" in name:
        prefix = name.split("*")[0]
        return any(k.startswith(prefix) for k in keys)
    return name in keys


def check_keys(doc):
    problems = []
    keys = known_keys()
    for header, rows in doc.tables():
        cols = [i for i, h in enumerate(header) if re.search(r"\bkeys?\b", h.lower())]
        for n, cells in rows:
            for col in cols:
                if col >= len(cells):
                    continue
                for span in ticked(cells[col]):
                    for name in key_components(span):
                        if not key_known(name, keys):
                            problems.append(f"{rel(doc.path)}:{n}: key `{name}` (in `{span}`): "
                                            "no reader asks for it")
    return problems


# --- Links ------------------------------------------------------------------------------------------

LINK_RE = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")


def slug(heading):
    """The anchor a heading gets on GitHub."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


@functools.lru_cache(maxsize=None)
def anchors(path):
    found = set()
    for line in Markdown(path).prose.split("\n"):
        m = re.match(r"^#{1,6}\s+(.+?)\s*#*\s*$", line)
        if m:
            found.add(slug(m.group(1)))
    return found


def check_links(doc):
    problems = []
    for m in LINK_RE.finditer(doc.prose):
        target = m.group(1)
        if re.match(r"^[a-z][a-z0-9+.-]*:", target):  # http:, https:, mailto:, ...
            continue
        n = doc.line_of(m.start())
        path, _, anchor = target.partition("#")
        full = os.path.normpath(os.path.join(os.path.dirname(doc.path), path)) if path \
            else doc.path
        if not os.path.exists(full):
            problems.append(f"{rel(doc.path)}:{n}: link {target}: no such file")
            continue
        if anchor and full.endswith(".md") and anchor not in anchors(full):
            problems.append(f"{rel(doc.path)}:{n}: link {target}: no such heading")
    return problems


# --- All --------------------------------------------------------------------------------------------

def check(paths):
    problems = []
    for path in paths:
        doc = Markdown(path)
        design = os.path.abspath(path) == os.path.join(ROOT, "docs/design.md")
        problems += check_flags(doc) + check_topics(doc, design) + check_keys(doc) + \
            check_links(doc)
    return problems
