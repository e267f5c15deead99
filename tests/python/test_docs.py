"""Every document the project cites exists, and so does every section and item it cites.

Code comments cite docs/design.md by section title (`docs/design.md "Topics"`) and
docs/paper.md by item number (`docs/paper.md item 6`, `docs/paper.md 6`, or `(item 6)` in a
file that cites docs/paper.md). Any `NAME.md` mentioned in a source, data or document file
must be a file of the repository.

Run: /usr/bin/python3 -m unittest tests/python/test_docs.py
"""

import os
import re
import unittest

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir,
                                     os.pardir))
DESIGN = os.path.join(ROOT, "docs", "design.md")
PAPER = os.path.join(ROOT, "docs", "paper.md")

# Where citations can be: every text file of these kinds outside the build and run trees.
EXTENSIONS = (".cpp", ".hpp", ".h", ".py", ".idl", ".yaml", ".yml", ".sh", ".txt", ".md",
              ".cmake", ".json", ".html")
SKIP_DIRS = {".git", "build", "runs", "__pycache__", ".cache"}
# Names of files the code writes into a run directory: mentioned, but not documents.
OUTPUT_FILES = {"soak_report.md", "frontier.md"}

DOC_RE = re.compile(r"[A-Za-z0-9_./-]*[A-Za-z0-9_-]\.md\b")
DESIGN_SECTION_RE = re.compile(r'docs/design\.md,?\s*"([^"]+)"')
PAPER_ITEM_RE = re.compile(r"docs/paper\.md(?:\s+item)?\s+(\d+)")
ITEM_RE = re.compile(r"\(item (\d+)\)")


def source_files():
    for dirpath, dirnames, filenames in os.walk(ROOT):
        dirnames[:] = [d for d in dirnames if d not in SKIP_DIRS and not d.startswith("build")]
        for name in filenames:
            path = os.path.join(dirpath, name)
            # The docs tests themselves name missing documents on purpose (their bad examples).
            if name.endswith(EXTENSIONS) and not re.match(r"test_docs\w*\.py$", name):
                yield path


def read(path):
    with open(path, encoding="utf-8", errors="replace") as f:
        return f.read()


def design_sections():
    """Titles of the '##' and '###' headings of docs/design.md, lower case."""
    return [m.group(1).strip().lower()
            for m in re.finditer(r"^#{2,3}\s+(.+)$", read(DESIGN), re.MULTILINE)]


def paper_items():
    """Numbers of the top-level numbered items of docs/paper.md, in order."""
    return [int(m.group(1)) for m in re.finditer(r"^(\d+)\.\s", read(PAPER), re.MULTILINE)]


def citations(pattern, only_if=None):
    """(file, line, captured text) for every match of `pattern` in the source files."""
    found = []
    for path in source_files():
        text = read(path)
        if only_if is not None and only_if not in text:
            continue
        for m in pattern.finditer(text):
            line = text.count("\n", 0, m.start()) + 1
            found.append((os.path.relpath(path, ROOT), line, m.group(1) if m.groups()
                          else m.group(0)))
    return found


class DocsTest(unittest.TestCase):
    def test_cited_documents_exist(self):
        missing = []
        for rel, line, name in citations(DOC_RE):
            if os.path.basename(name) in OUTPUT_FILES:
                continue
            here = os.path.dirname(os.path.join(ROOT, rel))
            name = name.lstrip("/")  # "${PROJECT_SOURCE_DIR}/README.md"
            candidates = [os.path.join(ROOT, name), os.path.join(here, name)]
            if not any(os.path.isfile(os.path.normpath(c)) for c in candidates):
                missing.append(f"{rel}:{line}: {name}")
        self.assertEqual(missing, [], "documents cited but not in the repository")

    def test_cited_design_sections_exist(self):
        sections = design_sections()
        self.assertIn("topics", sections)  # the parser reads the headings at all
        cited = citations(DESIGN_SECTION_RE)
        self.assertGreater(len(cited), 5)
        missing = [f"{rel}:{line}: \"{title}\"" for rel, line, title in cited
                   if not any(title.strip().lower() in s for s in sections)]
        self.assertEqual(missing, [], "docs/design.md sections cited but missing")

    def test_paper_items_numbered_in_order(self):
        items = paper_items()
        self.assertGreater(len(items), 10)
        self.assertEqual(items, list(range(1, len(items) + 1)))

    def test_cited_paper_items_exist(self):
        items = set(paper_items())
        cited = citations(PAPER_ITEM_RE) + citations(ITEM_RE, only_if="docs/paper.md")
        self.assertGreater(len(cited), 10)
        missing = [f"{rel}:{line}: item {n}" for rel, line, n in cited
                   if rel != os.path.join("docs", "paper.md") and int(n) not in items]
        self.assertEqual(missing, [], "docs/paper.md items cited but missing")

    def test_the_checks_can_fail(self):
        # A citation of a missing section, item or document is caught by the patterns above.
        self.assertEqual(DESIGN_SECTION_RE.search('docs/design.md "No such"').group(1), "No such")
        self.assertEqual(PAPER_ITEM_RE.search("docs/paper.md item 99").group(1), "99")
        self.assertEqual(PAPER_ITEM_RE.search("(docs/paper.md 6)").group(1), "6")
        self.assertEqual(DOC_RE.search("see notes/missing_doc.md item 3").group(0), "notes/missing_doc.md")
        self.assertNotIn(99, paper_items())
        self.assertFalse(any("no such" in s for s in design_sections()))


if __name__ == "__main__":
    unittest.main()
