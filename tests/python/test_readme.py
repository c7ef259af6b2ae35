"""The README runs as written: its "From Python" snippets, and its tour, whose commands print
what its samples show. Both run in a scratch directory that holds copies of configs/ and
sweeps/, an empty results/, and links to scripts/ and the build tree, so that what they
write stays out of the repository."""
import os
import re
import shutil
import subprocess
import tempfile
import unittest

SOURCE = os.environ.get("ROEOPT_SOURCE_DIR", ".")
BINARY = os.environ.get("ROEOPT_BINARY", os.path.join(SOURCE, "build", "roeopt"))


def readme_section(title):
    with open(os.path.join(SOURCE, "README.md")) as f:
        text = f.read()
    return text.split(f"\n## {title}\n", 1)[1].split("\n## ", 1)[0]


def from_python_snippets():
    return re.findall(r"```python\n(.*?)```", readme_section("From Python"), flags=re.S)


def tour_samples(section):
    """The tour's samples: (command, expected stdout lines) for every "$ command" line of its
    indented code blocks, with the lines up to the next command or the block's end."""
    samples = []
    block = []
    for line in section.split("\n") + [""]:
        if line.startswith("    ") and line.strip():
            block.append(line)
            continue
        if block:
            indent = min(len(b) - len(b.lstrip(" ")) for b in block)
            for b in (b[indent:] for b in block):
                if b.startswith("$ "):
                    samples.append((b[2:], []))
                elif samples:
                    samples[-1][1].append(b)
            block = []
    return samples


def main_job_command():
    """The last command of the README's first fresh-machine command: the main job."""
    section = readme_section("Fresh Debian 12 machine: two commands")
    first = next(line.strip() for line in section.split("\n") if line.startswith("    scripts/install-deps.sh"))
    return first.split(" && ")[-1]


# What may differ between the tour's samples and a rerun, and why:
# - timings ("3 in 0.00177 s", "solved now in 0.184 s", the "solve time:" line) and the
#   table's creation date;
# - the build's commit (inspect prints "roeopt 0.1.0 (48e0af586136)"), and the thread
#   count, which is the machine's core count ("on 2 threads", ", 2 threads");
# Each becomes a placeholder on both sides before they are compared.
VARYING = [
    (re.compile(r"\bin \d+(?:\.\d+)?(?:e[-+]?\d+)? s\b"), "in <time> s"),
    (re.compile(r"^solve time: .*$"), "solve time: <times>"),
    (re.compile(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ"), "<date>"),
    (re.compile(r"(roeopt \d+\.\d+\.\d+) \([0-9a-f]+(?:-dirty)?\)"), r"\1 (<commit>)"),
    (re.compile(r"\b\d+ threads?\b"), "<n> threads"),
]
NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")


def normalised(line):
    for pattern, placeholder in VARYING:
        line = pattern.sub(placeholder, line)
    return line


def numbers_agree(expected, actual):
    """Numbers printed by the program agree when equal. A computed value printed to 6 or
    more significant digits may also differ by one unit in its last digit: glibc picks its
    sin, cos and exp code by CPU (with FMA or without), and a result that differs in its
    last bits can round the other way there. Residuals at rounding level (below 1e-9 in
    magnitude: the terminal error, the lambda_m(tf) error, the primer angle) are rounding
    noise, and any two such values agree. Counts and short numbers must be equal."""
    if expected == actual:
        return True
    e, a = float(expected), float(actual)
    if abs(e) < 1e-9 and abs(a) < 1e-9:
        return True
    mantissa = re.split(r"[eE]", expected)[0]
    if len(mantissa.replace("-", "").replace("+", "").replace(".", "").lstrip("0")) < 6:
        return False
    exponent = int(re.split(r"[eE]", expected)[1]) if re.search(r"[eE]", expected) else 0
    decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
    unit = 10.0 ** (exponent - decimals)
    return abs(e - a) <= unit * (1 + 1e-9)


def line_mismatch(expected, actual):
    """None if the rerun's line matches the sample's, else why not."""
    e, a = normalised(expected), normalised(actual)
    if NUMBER.sub("#", e) != NUMBER.sub("#", a):
        return f"text differs:\n  README: {expected}\n  rerun:  {actual}"
    for x, y in zip(NUMBER.findall(e), NUMBER.findall(a)):
        if not numbers_agree(x, y):
            return f"{x} (README) against {y} (rerun):\n  README: {expected}\n  rerun:  {actual}"
    return None


def scratch_directory():
    work = tempfile.mkdtemp(prefix="roeopt-readme-")
    for name in ("configs", "sweeps"):
        shutil.copytree(os.path.join(SOURCE, name), os.path.join(work, name))
    os.mkdir(os.path.join(work, "results"))
    os.symlink(os.path.abspath(os.path.join(SOURCE, "scripts")), os.path.join(work, "scripts"))
    os.symlink(os.path.dirname(os.path.abspath(BINARY)), os.path.join(work, "build"))
    return work


class ReadmeSnippets(unittest.TestCase):
    def test_from_python(self):
        snippets = from_python_snippets()
        self.assertGreaterEqual(len(snippets), 2)
        work = scratch_directory()
        cwd = os.getcwd()
        try:
            os.chdir(work)
            namespace = {}
            for k, code in enumerate(snippets):
                with self.subTest(snippet=k):
                    exec(compile(code, f"README.md From Python snippet {k + 1}", "exec"), namespace)
            self.assertTrue(os.path.exists(os.path.join(work, "results", "smoke.h5")))
        finally:
            os.chdir(cwd)
            shutil.rmtree(work)


class ReadmeTour(unittest.TestCase):
    def test_samples_match(self):
        """Unit checks of the comparison itself: a timing is tolerated, a changed result
        is not."""
        self.assertIsNone(line_mismatch("  iterations  3 in 0.00177 s (cold)", "  iterations  3 in 0.0458 s (cold)"))
        self.assertIsNone(line_mismatch("dual bound 0.395213 m/s", "dual bound 0.395214 m/s"))
        self.assertIsNotNone(line_mismatch("dual bound 0.395213 m/s", "dual bound 0.395215 m/s"))
        self.assertIsNotNone(line_mismatch("thrust 0.07 N", "thrust 0.08 N"))
        self.assertIsNotNone(line_mismatch("6 points (converged 4,", "6 points (converged 5,"))
        self.assertIsNotNone(line_mismatch("path cold, termination converged", "path warm, termination converged"))
        self.assertIsNone(line_mismatch("terminal error 6.83e-10 m", "terminal error 2.1e-11 m"))
        self.assertIsNotNone(line_mismatch("terminal error 6.83e-10 m", "terminal error 5.1e-08 m"))

    def test_tour(self):
        """The tour's commands, after the main job, in a scratch directory: each exits 0 and
        prints its sample, line for line. Paths under /tmp/ in a command and its sample are
        moved into the scratch directory."""
        samples = tour_samples(readme_section("A five-minute tour"))
        self.assertGreaterEqual(len(samples), 5)
        self.assertTrue(all(expected for _, expected in samples))  # each command shows its output
        work = scratch_directory()
        try:
            env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1")
            env.pop("PYTHONPATH", None)  # the tour sets its own
            main = subprocess.run(main_job_command(), shell=True, cwd=work, env=env, capture_output=True, text=True)
            self.assertEqual(main.returncode, 0, main.stderr)
            for command, expected in samples:
                with self.subTest(command=command):
                    tmp = os.path.join(work, "tmp") + "/"
                    os.makedirs(tmp, exist_ok=True)
                    run = subprocess.run(command.replace("/tmp/", tmp), shell=True, cwd=work, env=env,
                                         capture_output=True, text=True, executable="/bin/bash")
                    self.assertEqual(run.returncode, 0, f"{command}\n{run.stderr}")
                    actual = run.stdout.replace(tmp, "/tmp/").rstrip("\n").split("\n")
                    self.assertEqual(len(actual), len(expected),
                                     f"{command}: {len(actual)} lines, the README shows {len(expected)}:\n" +
                                     "\n".join(actual))
                    for e, a in zip(expected, actual):
                        problem = line_mismatch(e, a)
                        self.assertIsNone(problem, f"{command}: {problem}")
        finally:
            shutil.rmtree(work)


if __name__ == "__main__":
    unittest.main()
