#!/usr/bin/python3
"""Self-test of run_doc_examples.py: a page whose examples work passes (with the substitution
applied), one failing block fails naming its line, and a page without examples fails."""
import os
import subprocess
import sys
import tempfile
import unittest

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "run_doc_examples.py")


def run(text, *subs):
    with tempfile.NamedTemporaryFile("w", suffix=".md", delete=False) as f:
        f.write(text)
    try:
        r = subprocess.run([sys.executable, SCRIPT, f.name, *subs], capture_output=True, text=True)
        return r.returncode, r.stdout
    finally:
        os.unlink(f.name)


class RunDocExamples(unittest.TestCase):
    def test_working_examples_pass_with_substitution(self):
        code, out = run("# Page\n\n```python\nimport sys\nassert 'B' == 'B'\nprint('x')\n```\n\n"
                        "```sh\nfalse\n```\n\n```python\nassert 'A' == 'B'\n```\n", "A=B")
        self.assertEqual(code, 0, out)
        self.assertEqual(out.count(": ok"), 2)

    def test_failing_block_fails_with_its_line(self):
        code, out = run("# Page\n\n```python\nprint(1)\n```\n\ntext\n\n```python\n"
                        "raise SystemExit('broken example')\n```\n")
        self.assertEqual(code, 1)
        self.assertIn(":10: example failed", out)
        self.assertIn("broken example", out)

    def test_page_without_examples_fails(self):
        code, out = run("# Page\n\n```sh\necho hi\n```\n")
        self.assertEqual(code, 1)
        self.assertIn("no python example", out)


if __name__ == "__main__":
    unittest.main()
