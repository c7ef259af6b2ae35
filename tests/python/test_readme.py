"""The README's "From Python" snippets run as written (issue 12), in a scratch copy of
configs/ and sweeps/ so that the sweep they run writes there, not into results/."""
import os
import re
import shutil
import tempfile
import unittest

SOURCE = os.environ.get("ROEOPT_SOURCE_DIR", ".")


def from_python_snippets():
    with open(os.path.join(SOURCE, "README.md")) as f:
        text = f.read()
    section = text.split("\n## From Python\n", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"```python\n(.*?)```", section, flags=re.S)


class ReadmeSnippets(unittest.TestCase):
    def test_from_python(self):
        snippets = from_python_snippets()
        self.assertGreaterEqual(len(snippets), 2)
        work = tempfile.mkdtemp(prefix="roeopt-readme-")
        cwd = os.getcwd()
        try:
            for name in ("configs", "sweeps"):
                shutil.copytree(os.path.join(SOURCE, name), os.path.join(work, name))
            os.mkdir(os.path.join(work, "results"))
            os.chdir(work)
            namespace = {}
            for k, code in enumerate(snippets):
                with self.subTest(snippet=k):
                    exec(compile(code, f"README.md From Python snippet {k + 1}", "exec"), namespace)
            self.assertTrue(os.path.exists(os.path.join(work, "results", "smoke.h5")))
        finally:
            os.chdir(cwd)
            shutil.rmtree(work)


if __name__ == "__main__":
    unittest.main()
