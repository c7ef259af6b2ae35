#!/usr/bin/python3
"""ctest `examples` (label examples): every scripts/examples/*.py writes a non-empty PNG.

Needs PYTHONPATH=<build>/python; run from the source directory."""
import glob
import os
import subprocess
import sys
import tempfile
import time

here = os.path.dirname(os.path.abspath(__file__))
scripts = sorted(glob.glob(os.path.join(here, "..", "..", "scripts", "examples", "*.py")))
failures = 0
with tempfile.TemporaryDirectory(prefix="roeopt-examples-") as work:
    for script in scripts:
        out = os.path.join(work, os.path.basename(script).replace(".py", ".png"))
        start = time.perf_counter()
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join(os.path.abspath(p) for p in env.get("PYTHONPATH", "").split(os.pathsep) if p)
        done = subprocess.run([sys.executable, script, "-o", out], capture_output=True, text=True, cwd=work, env=env)
        seconds = time.perf_counter() - start
        with open(out, "rb") if os.path.exists(out) else open(os.devnull, "rb") as f:
            png = f.read(8) == b"\x89PNG\r\n\x1a\n"
        if done.returncode != 0 or not png:
            failures += 1
            print(f"FAIL: {os.path.basename(script)} (exit {done.returncode}, png {png})\n{done.stdout}{done.stderr}")
        else:
            print(f"ok: {os.path.basename(script)} in {seconds:.1f} s ({os.path.getsize(out)} bytes)")
if not scripts:
    print("FAIL: no scripts/examples/*.py")
    failures = 1
sys.exit(1 if failures else 0)
