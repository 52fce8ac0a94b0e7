#!/usr/bin/env python3
"""bench/run_folder.py: a run writes into a new folder with its manifest, and never into an
existing folder or over a file git tracks unless --force says so."""
import contextlib
import glob
import io
import os
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "bench"))
import run_folder  # noqa: E402


def read(path):
    with open(path) as f:
        return f.read()


def error_of(call):
    with contextlib.redirect_stderr(io.StringIO()):
        try:
            call()
        except SystemExit as e:
            return str(e.code)
    return None


class RunFolderTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.results = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def test_a_run_gets_a_new_dated_folder_each_time(self):
        first = run_folder.RunFolder("demo", results=self.results, command="bench/demo.py --x 1")
        second = run_folder.RunFolder("demo", results=self.results, command="bench/demo.py --x 1")
        name = os.path.basename(first.path)
        self.assertRegex(name, r"^\d{4}-\d{2}-\d{2}_demo$")
        self.assertEqual(os.path.basename(second.path), name + "-2")

    def test_the_manifest_names_the_command_commit_machine_and_every_file(self):
        run = run_folder.RunFolder("demo", results=self.results, command="bench/demo.py --x 1")
        with open(run.file("out.csv", "one row per case"), "w") as f:
            f.write("a\n")
        text = read(os.path.join(run.path, "manifest.md"))
        self.assertIn("`bench/demo.py --x 1`", text)
        self.assertIn("**Commit:**", text)
        self.assertIn("CPUs", text)
        self.assertIn("| `out.csv` | one row per case |", text)
        self.assertEqual(run_folder.unlisted(run.path), [])

    def test_an_existing_out_folder_needs_force(self):
        out = os.path.join(self.results, "mine")
        os.makedirs(out)
        with open(os.path.join(out, "manifest.md"), "w") as f:
            f.write("# the earlier run\n")
        message = error_of(lambda: run_folder.RunFolder("demo", out=out, command="x"))
        self.assertIn("--force", message)
        self.assertEqual(read(os.path.join(out, "manifest.md")), "# the earlier run\n")
        run = run_folder.RunFolder("demo", out=out, force=True, command="bench/demo.py --again")
        text = read(os.path.join(run.path, "manifest.md"))
        self.assertTrue(text.startswith("# the earlier run\n"), "the earlier run's manifest stays")
        self.assertIn("bench/demo.py --again", text)

    def test_a_new_out_folder_is_made(self):
        out = os.path.join(self.results, "a", "b")
        run = run_folder.RunFolder("demo", out=out, command="x")
        self.assertEqual(run.path, out)
        self.assertTrue(os.path.exists(os.path.join(out, "manifest.md")))

    def test_a_tracked_file_is_not_overwritten_without_force(self):
        tracked = os.path.join(ROOT, "README.md")  # the tests run in a git checkout (CI: a clean clone)
        self.assertIn("--force", error_of(lambda: run_folder.refuse_tracked(tracked, force=False)))
        self.assertIsNone(error_of(lambda: run_folder.refuse_tracked(tracked, force=True)))
        untracked = os.path.join(self.results, "x.json")
        open(untracked, "w").close()
        self.assertIsNone(error_of(lambda: run_folder.refuse_tracked(untracked, force=False)))

    def test_a_folder_of_tracked_files_is_not_written_into_without_force(self):
        tracked = sorted(glob.glob(os.path.join(ROOT, "bench", "results", "*", "")))[0]  # a kept run's folder
        self.assertIn("--force", error_of(lambda: run_folder.refuse_tracked_folder(tracked, force=False)))
        self.assertIsNone(error_of(lambda: run_folder.refuse_tracked_folder(tracked, force=True)))
        self.assertIsNone(error_of(lambda: run_folder.refuse_tracked_folder(self.results, force=False)))

    def test_tee_copies_what_is_printed(self):
        run = run_folder.RunFolder("demo", results=self.results, command="x")
        saved = sys.stdout
        sys.stdout = io.StringIO()
        try:
            run.tee("table.md", "the table")
            print("| a | b |")
            sys.stdout.flush()
        finally:
            sys.stdout.copy.close()
            sys.stdout = saved
        self.assertEqual(read(os.path.join(run.path, "table.md")), "| a | b |\n")

    def test_the_shell_interface_makes_the_folder_and_lists_files(self):
        script = os.path.join(ROOT, "bench", "run_folder.py")
        out = os.path.join(self.results, "sh")
        r = subprocess.run([sys.executable, script, "new", "wire-encodings", "--out", out, "--", "bench/x.sh", "--y"],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(r.stdout.strip(), out)
        subprocess.run([sys.executable, script, "add", out, "output.txt", "what it printed"], check=True)
        text = read(os.path.join(out, "manifest.md"))
        self.assertIn("`bench/x.sh --y`", text)
        self.assertIn("| `output.txt` | what it printed |", text)
        again = subprocess.run([sys.executable, script, "new", "wire-encodings", "--out", out, "--", "x"],
                               capture_output=True, text=True)
        self.assertNotEqual(again.returncode, 0)
        self.assertIn("--force", again.stderr)


if __name__ == "__main__":
    unittest.main()
