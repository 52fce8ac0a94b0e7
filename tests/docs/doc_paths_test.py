#!/usr/bin/env python3
"""Every result and figure the text cites can be found: each `bench/results/...`, `docs/...` and
`platforms/...` path named in the Markdown files and the scripts that draw or write results
exists (a glob matches something), every relative link or image of a Markdown file resolves,
docs/ holds no CSV or JSON, and every folder of bench/results/ has a manifest.md that lists each
of its files."""
import glob
import os
import re
import sys
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "bench"))
import run_folder  # noqa: E402

TEXTS = ["README.md", "BENCHMARKS.md", "docs/*.md", "bench/*.md", "bench/results/*/manifest.md",
         "docs/figures/*.py", "bench/*.py", "bench/*.sh", "scripts/simulate", "platforms/*.xml"]
# A path starts at a word boundary; <...> marks a template (bench/results/<date>_<study>/), not a path.
PATH = re.compile(r"(?<![\w./-])((?:bench/results|docs|platforms)/[\w.*<>/+-]*)")
LINK = re.compile(r"\]\(([^)\s]+)\)|<img [^>]*src=\"([^\"]+)\"")


def texts():
    for pattern in TEXTS:
        yield from sorted(glob.glob(os.path.join(ROOT, pattern)))


def cited_paths(path):
    """(line number, path) for every repository path the file names. A manifest's "Moved" line
    names where its files were before (issue 31) and is history, not a reference."""
    with open(path, encoding="utf-8") as f:
        for number, line in enumerate(f, 1):
            if line.startswith("- **Moved**"):
                continue
            for m in PATH.finditer(line):
                cited = m.group(1).rstrip(".:")
                if "<" not in cited and ">" not in cited:
                    yield number, cited


def exists(relative):
    full = os.path.join(ROOT, relative)
    return bool(glob.glob(full)) if "*" in relative else os.path.exists(full)


class DocPathsTest(unittest.TestCase):
    def test_every_cited_path_exists(self):
        dangling = [f"{os.path.relpath(text, ROOT)}:{n}: {cited}"
                    for text in texts() for n, cited in cited_paths(text) if not exists(cited)]
        self.assertEqual(dangling, [], "paths named in the text that do not exist:\n" + "\n".join(dangling))

    def test_every_relative_link_resolves(self):
        broken = []
        for text in (t for t in texts() if t.endswith(".md")):
            with open(text, encoding="utf-8") as f:
                for number, line in enumerate(f, 1):
                    for m in LINK.finditer(line):
                        target = (m.group(1) or m.group(2)).split("#")[0]
                        if not target or re.match(r"[a-z]+:", target):
                            continue  # an anchor in the page, or a URL
                        if not os.path.exists(os.path.join(os.path.dirname(text), target)):
                            broken.append(f"{os.path.relpath(text, ROOT)}:{number}: {target}")
        self.assertEqual(broken, [], "links that resolve to nothing:\n" + "\n".join(broken))

    def test_docs_hold_no_results(self):
        found = [os.path.relpath(p, ROOT) for ext in ("csv", "json")
                 for p in glob.glob(os.path.join(ROOT, "docs", "**", f"*.{ext}"), recursive=True)]
        self.assertEqual(found, [], "results belong in bench/results/<date>_<study>/ (bench/README.md)")

    def test_every_results_folder_has_a_manifest_listing_its_files(self):
        folders = sorted(p for p in glob.glob(os.path.join(ROOT, "bench", "results", "*")) if os.path.isdir(p))
        self.assertTrue(folders, "bench/results/ has no folders")
        problems = []
        for folder in folders:
            name = os.path.relpath(folder, ROOT)
            if not os.path.exists(os.path.join(folder, "manifest.md")):
                problems.append(f"{name}: no manifest.md")
                continue
            problems += [f"{name}: {f} is not in manifest.md" for f in run_folder.unlisted(folder)]
        loose = [os.path.relpath(p, ROOT) for p in glob.glob(os.path.join(ROOT, "bench", "results", "*")) if os.path.isfile(p)]
        problems += [f"{p}: a file outside any run's folder" for p in loose]
        self.assertEqual(problems, [], "\n".join(problems))


if __name__ == "__main__":
    unittest.main()
