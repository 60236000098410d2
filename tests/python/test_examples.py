"""The README's examples: examples/python/optimum.py runs and prints the optimum, and README.md
shows each example (Python, C++, JavaScript) verbatim, so the README cannot drift from the files
the tests run (tests/package/consumer_test.cmake runs the C++ one, tests/npm/ the JavaScript one).

Run by ctest (python_tests) with PYTHONPATH on the built module and CASEVAC_ASSETS_DIR the assets.
"""
import os
import subprocess
import sys
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
ASSETS = os.environ["CASEVAC_ASSETS_DIR"]
EXAMPLES = ("examples/python/optimum.py", "examples/consumer/main.cpp",
            "examples/consumer/CMakeLists.txt", "examples/js/optimum.mjs")


class ExamplesTest(unittest.TestCase):
    def test_the_python_example_prints_the_optimum_of_paper_5x5(self):
        done = subprocess.run(
            [sys.executable, os.path.join(ROOT, "examples/python/optimum.py"),
             os.path.join(ASSETS, "scenarios", "paper-5x5.json")],
            capture_output=True, text=True, timeout=120)
        self.assertEqual(done.returncode, 0, done.stderr)
        self.assertEqual(done.stdout, "optimum 294.0\none game with the optimal policy: score 294\n")

    def test_the_readme_shows_every_example_verbatim(self):
        with open(os.path.join(ROOT, "README.md"), encoding="utf-8") as f:
            readme = f.read()
        for example in EXAMPLES:
            with self.subTest(example=example):
                with open(os.path.join(ROOT, example), encoding="utf-8") as f:
                    self.assertIn(f.read(), readme)


if __name__ == "__main__":
    unittest.main()
