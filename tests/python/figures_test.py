#!/usr/bin/env python3
"""tools/figures.py's handling of the documents, with stand-in blocks (no phstudio runs): it rewrites
only the blocks a document marks, leaves a document without markers as it is, --check fails on a
stale block and on nothing else, and unknown or unpaired markers are refused.
   python3 tests/python/figures_test.py [PATH/TO/phstudio]"""
import contextlib
import io
import os
import stat
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "tools"))
import figures  # noqa: E402

CALLS = []


def stand_in(text):
    def make(ph):
        CALLS.append(text)
        return text
    return make


class Figures(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.exe = os.path.join(self.tmp.name, "phstudio")
        with open(self.exe, "w") as f:
            f.write("#!/bin/sh\nexit 3\n")  # never run: the stand-ins do not call it
        os.chmod(self.exe, stat.S_IRWXU)
        self.saved = dict(figures.BLOCKS)
        figures.BLOCKS.clear()
        figures.BLOCKS.update({
            "table": (stand_in("| a | b |\n|---|---|\n| 1 | 2 |"), "a table"),
            "number": (stand_in("42"), "an inline number"),
            "slow": (stand_in("never asked for"), "a block no document marks"),
        })
        CALLS.clear()

    def tearDown(self):
        figures.BLOCKS.clear()
        figures.BLOCKS.update(self.saved)
        self.tmp.cleanup()

    def doc(self, name, text):
        path = os.path.join(self.tmp.name, name)
        with open(path, "w") as f:
            f.write(text)
        return path

    def main(self, *args):
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = figures.main(["--phstudio", self.exe] + list(args))
        return rc, out.getvalue(), err.getvalue()

    def read(self, path):
        with open(path) as f:
            return f.read()

    def test_rewrites_only_the_marked_blocks_and_runs_only_their_generators(self):
        marked = self.doc("a.md", "Intro.\n<!-- figures:table -->\nold\n<!-- /figures:table -->\n"
                                  "It took <!-- figures:number -->7<!-- /figures:number --> solves.\n")
        plain = self.doc("b.md", "No markers; figures: 1, 2, 3 typed by hand.\n")
        rc, _, err = self.main("--check", marked, plain)
        self.assertEqual(rc, 1)
        self.assertIn("a.md", err)
        self.assertNotIn("b.md", err)
        self.assertEqual(self.read(marked).count("old"), 1)  # --check writes nothing
        rc, _, _ = self.main(marked, plain)
        self.assertEqual(rc, 0)
        self.assertEqual(self.read(marked), "Intro.\n<!-- figures:table -->\n| a | b |\n|---|---|\n| 1 | 2 |\n"
                                            "<!-- /figures:table -->\nIt took <!-- figures:number -->42<!-- /figures:number --> solves.\n")
        self.assertEqual(self.read(plain), "No markers; figures: 1, 2, 3 typed by hand.\n")
        self.assertNotIn("never asked for", CALLS)
        self.assertEqual(self.main("--check", marked, plain)[0], 0)  # now current

    def test_a_figure_edited_by_hand_fails_the_check(self):
        path = self.doc("c.md", "<!-- figures:number -->42<!-- /figures:number -->\n")
        self.assertEqual(self.main("--check", path)[0], 0)
        self.doc("c.md", "<!-- figures:number -->43<!-- /figures:number -->\n")
        rc, out, _ = self.main("--check", path)
        self.assertEqual(rc, 1)
        self.assertIn("-<!-- figures:number -->43", out)
        self.assertIn("+<!-- figures:number -->42", out)

    def test_unknown_and_unpaired_markers_are_refused(self):
        unknown = self.doc("d.md", "<!-- figures:nonesuch -->\n<!-- /figures:nonesuch -->\n")
        rc, _, err = self.main("--check", unknown)
        self.assertEqual(rc, 2)
        self.assertIn("unknown figures block 'nonesuch'", err)
        unpaired = self.doc("e.md", "<!-- figures:table -->\nno end\n")
        rc, _, err = self.main(unpaired)
        self.assertEqual(rc, 2)
        self.assertIn("without its pair", err)
        self.assertEqual(self.read(unpaired), "<!-- figures:table -->\nno end\n")

    def test_long_lines_are_wrapped_keeping_numbers_with_their_units(self):
        text = "- **Item:** " + " ".join(f"word {k} mm," for k in range(40))
        wrapped = figures.wrap(text)
        lines = wrapped.split("\n")
        self.assertGreater(len(lines), 1)
        for line in lines:
            self.assertLessEqual(len(line), figures.WIDTH)
            self.assertFalse(line.rstrip().endswith(tuple(f" {k}" for k in range(40))), line)
        self.assertTrue(all(line.startswith("  ") for line in lines[1:]))
        self.assertEqual(" ".join(w for w in wrapped.split()), " ".join(text.split()))


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1])
