"""`import roeopt`: the module against the CLI, its errors, threads, sweeps.

Run by ctest (`python`) with Debian's /usr/bin/python3; needs ROEOPT_BINARY,
ROEOPT_SOURCE_DIR and PYTHONPATH=<build>/python."""
import concurrent.futures
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import h5py
import numpy as np
import yaml

import roeopt

BINARY = os.path.abspath(os.environ.get("ROEOPT_BINARY", "build/roeopt"))
SOURCE = os.path.abspath(os.environ.get("ROEOPT_SOURCE_DIR", "."))
CONFIGS = os.path.join(SOURCE, "configs")
# Wall-clock figures: the only fields two runs of one solve may disagree on.
TIMING_KEYS = {"solve_time_s"}


def config(name):
    return os.path.join(CONFIGS, name)


def cli_json(*args):
    done = subprocess.run([BINARY, *args, "--json"], capture_output=True, text=True)
    return done.returncode, json.loads(done.stdout)


def without_timing(fields):
    return {k: v for k, v in fields.items() if k not in TIMING_KEYS}



def run_watching_this_thread(call, result):
    """Runs call() in a thread while this one keeps running Python, and returns this
    thread's longest pause (s): with the GIL released during the library's work it stays
    far below the call's time. result gets "value" and "seconds"."""

    def work():
        start = time.perf_counter()
        result["value"] = call()
        result["seconds"] = time.perf_counter() - start

    worker = threading.Thread(target=work)
    worker.start()
    longest, last = 0.0, time.perf_counter()
    while worker.is_alive():
        now = time.perf_counter()
        longest = max(longest, now - last)
        last = now
    worker.join()
    return longest

class SolveAgainstCli(unittest.TestCase):
    CASES = ["case-b-planar-25.4.yaml", "case-c-3d-12.7.yaml", "case-a-rephasing-750km.yaml",
             "case-c-3d-literal-12.7mN.yaml"]  # the last one infeasible

    def test_field_for_field(self):
        for name in self.CASES:
            with self.subTest(config=name):
                _, expected = cli_json("solve", config(name))
                result = roeopt.solve(config(name))
                got = result.to_dict()
                self.assertEqual(sorted(got), sorted(expected))
                self.assertEqual(without_timing(got), without_timing(expected))
                for key in expected:  # every JSON field is an attribute (mass_kg: the trajectory's)
                    if key != "mass_kg":
                        self.assertEqual(json.dumps(getattr(result, key)), json.dumps(got[key]), key)
                if result.status != "infeasible":
                    self.assertEqual(result.mass_kg[0], got["mass_kg"])

    def test_trajectory_equals_out_file(self):
        work = tempfile.mkdtemp(prefix="roeopt-py-")
        try:
            out = os.path.join(work, "b.h5")
            subprocess.run([BINARY, "solve", config("case-b-planar-25.4.yaml"), "--out", out], check=True,
                           stdout=subprocess.DEVNULL)
            r = roeopt.solve(config("case-b-planar-25.4.yaml"))
            with h5py.File(out, "r") as f:
                t = f["trajectory"]
                for name in ("t_s", "arg_latitude_rad", "roe_m", "mass_kg", "thrust_on", "alpha_rad", "beta_rad",
                             "switching_function", "hill_m"):
                    np.testing.assert_array_equal(getattr(r, name), t[name][()], err_msg=name)
            n = len(r.t_s)
            self.assertEqual(r.roe_m.shape, (n, 6))
            self.assertEqual(r.hill_m.shape, (n, 3))
            self.assertAlmostEqual(r.mass_kg[-1], r.final_mass_kg, delta=1e-9)  # dense output at tf
        finally:
            shutil.rmtree(work)

    def test_infeasible_has_no_trajectory(self):
        r = roeopt.solve(config("case-c-3d-literal-12.7mN.yaml"))
        self.assertEqual(r.status, "infeasible")
        self.assertIsNone(r.delta_v_mps)
        self.assertIsNone(r.t_s)

    def test_dict_config_and_set(self):
        with open(config("case-b-planar-25.4.yaml")) as f:
            as_dict = yaml.safe_load(f)
        from_file = roeopt.solve(config("case-b-planar-25.4.yaml"), set={"deputy.thrust_N": 0.05}, trajectory=False)
        from_dict = roeopt.solve(as_dict, set=["deputy.thrust_N=0.05"], trajectory=False)
        _, cli = cli_json("solve", config("case-b-planar-25.4.yaml"), "--set", "deputy.thrust_N=0.05")
        from_dict_fields = without_timing(from_dict.to_dict())
        self.assertEqual(from_dict_fields.pop("config_file"), "<dict>")
        self.assertEqual(from_dict_fields, {k: v for k, v in without_timing(cli).items() if k != "config_file"})
        self.assertEqual(without_timing(from_file.to_dict()), without_timing(cli))
        self.assertEqual(from_dict.thrust_N, 0.05)
        self.assertIn("thrust_N: 0.05", from_dict.config_yaml)

    def test_guess(self):
        cold = roeopt.solve(config("case-c-3d-12.7.yaml"), trajectory=False)
        for guess in (cold, cold.to_dict(), {"lambda0": cold.lambda0, "lambda_m0": cold.lambda_m0}):
            warm = roeopt.solve(config("case-c-3d-12.7.yaml"), guess=guess, trajectory=False)
            self.assertTrue(warm.warm_started)
            self.assertEqual(warm.status, "converged")
            self.assertLessEqual(warm.iterations, 2)
            self.assertAlmostEqual(warm.delta_v_mps, cold.delta_v_mps, delta=1e-9)
        work = tempfile.mkdtemp(prefix="roeopt-py-")
        try:
            path = os.path.join(work, "prev.json")
            with open(path, "w") as f:
                json.dump(cold.to_dict(), f)
            _, cli = cli_json("solve", config("case-c-3d-12.7.yaml"), "--guess-from", path)
            warm = roeopt.solve(config("case-c-3d-12.7.yaml"), guess=path, trajectory=False)
            self.assertEqual(without_timing(warm.to_dict()), without_timing(cli))
        finally:
            shutil.rmtree(work)

    def test_truth_reaches_the_config(self):
        # truth= becomes the config's `truth:` key, for a file as for a dict: a config
        # that knows the key takes it into its resolved YAML, one that does not names it.
        with open(config("case-b-planar-25.4.yaml")) as f:
            as_dict = yaml.safe_load(f)
        for c in (config("case-b-planar-25.4.yaml"), as_dict):
            try:
                r = roeopt.solve(c, truth={}, trajectory=False)
            except roeopt.ConfigError as e:
                self.assertTrue(e.key.startswith("truth"), e)
            else:
                self.assertIn("truth", r.config_yaml)

    def test_impulsive_against_cli(self):
        for extra, kwargs in (([], {}), (["--isp-s", "220"], {"isp_s": 220}),
                              (["--arg-latitudes-rad", "0,8.855,12.557"],
                               {"arg_latitudes_rad": [0, 8.855, 12.557]})):
            with self.subTest(extra=extra):
                _, cli = cli_json("impulsive", config("case-b-planar-25.4.yaml"), *extra)
                r = roeopt.impulsive(config("case-b-planar-25.4.yaml"), **kwargs)
                self.assertEqual(r.to_dict(), cli)
                self.assertEqual(r.impulses, cli["impulses"])

    def test_version(self):
        out = subprocess.run([BINARY, "--version"], check=True, capture_output=True, text=True).stdout
        self.assertEqual(out.split()[1], roeopt.__version__)
        self.assertIn(roeopt.git_commit, out)
        self.assertEqual(roeopt.solve(config("case-b-planar-25.4.yaml"), trajectory=False).roeopt_version,
                         f"{roeopt.__version__} ({roeopt.git_commit})")

    def test_docstrings(self):
        for f in (roeopt, roeopt.solve, roeopt.impulsive, roeopt.sweep, roeopt.open_table, roeopt.Result,
                  roeopt.Result.to_dict, roeopt.ConfigError):
            self.assertTrue(f.__doc__ and len(f.__doc__) > 40, f)


class Errors(unittest.TestCase):
    def base_dict(self):
        with open(config("case-b-planar-25.4.yaml")) as f:
            return yaml.safe_load(f)

    def test_rules_and_keys(self):
        bad = self.base_dict()
        bad["deputy"]["thrust_accel_mps2"] = -0.01
        with self.assertRaises(roeopt.ConfigError) as caught:
            roeopt.solve(bad)
        self.assertEqual(caught.exception.key, "deputy.thrust_accel_mps2")
        self.assertEqual(caught.exception.file, "<dict>")
        self.assertIn("must be positive", caught.exception.rule)
        self.assertIsInstance(caught.exception, ValueError)

        typo = self.base_dict()
        typo["deputy"]["thrust_accel"] = typo["deputy"].pop("thrust_accel_mps2")
        with self.assertRaises(roeopt.ConfigError) as caught:
            roeopt.solve(typo)
        self.assertIn("did you mean", str(caught.exception))

        with self.assertRaises(roeopt.ConfigError) as caught:
            roeopt.solve(config("case-b-planar-25.4.yaml"), set={"deputy.thrust": 1})
        self.assertIn("deputy.thrust", caught.exception.key)

        with self.assertRaises(roeopt.ConfigError) as caught:
            roeopt.solve(os.path.join(CONFIGS, "no-such-file.yaml"))
        self.assertIn("no-such-file.yaml", caught.exception.file)

        with self.assertRaises(roeopt.ConfigError):
            roeopt.impulsive(bad)
        with self.assertRaises(roeopt.ConfigError):
            roeopt.solve(config("case-b-planar-25.4.yaml"), guess={"lambda0": [1, 2, 3]})
        with self.assertRaises(TypeError):
            roeopt.solve(42)

    def test_same_message_as_cli(self):
        done = subprocess.run([BINARY, "solve", config("case-b-planar-25.4.yaml"), "--set", "deputy.mass_kg=0"],
                              capture_output=True, text=True)
        self.assertEqual(done.returncode, 65)
        with self.assertRaises(roeopt.ConfigError) as caught:
            roeopt.solve(config("case-b-planar-25.4.yaml"), set={"deputy.mass_kg": 0})
        self.assertIn(str(caught.exception), done.stderr)


class Threads(unittest.TestCase):
    def test_parallel_solves_from_python_threads(self):
        thrusts = [0.035, 0.04, 0.05, 0.06, 0.07, 0.08]
        jobs = [(config("case-c-3d-12.7.yaml"), {"deputy.thrust_N": t}) for t in thrusts]
        serial = [roeopt.solve(c, set=s, trajectory=False).delta_v_mps for c, s in jobs]
        with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
            parallel = list(pool.map(lambda job: roeopt.solve(job[0], set=job[1], trajectory=False).delta_v_mps,
                                     jobs))
        self.assertEqual(parallel, serial)

    def test_gil_released_during_solve(self):
        # A slow solve (case C stretched to 40 revolutions: ~0.6 s, the panels and the
        # certificate grow with the duration) in a thread while this thread keeps running
        # Python: its longest pause stays far below the solve. (The near-free-drift rescue
        # this used to run now converges in ~0.05 s through the impulsive seed.)
        base = config("case-c-3d-12.7.yaml")
        with open(base) as f:
            c = yaml.safe_load(f)
        c["maneuver"]["revolutions"] = 40
        result = {}
        longest = run_watching_this_thread(lambda: roeopt.solve(c, trajectory=False), result)
        self.assertGreater(result["seconds"], 0.1, "the solve should take a while for this test to mean anything")
        self.assertLess(longest, 0.5 * result["seconds"])


class IspTrade(unittest.TestCase):
    """roeopt.isp_trade against `roeopt isp-trade --json`: the same dict, the same refusal."""

    def test_field_for_field(self):
        code, expected = cli_json("isp-trade", config("power-case-b.yaml"))
        self.assertEqual(code, 0)
        # In a thread, while this one keeps running Python: with the GIL released during
        # the trade's solves, this thread's longest pause stays far below one trade. Three
        # trades in a row, for one takes ~0.1 s on the 2-core CI machine and the whole must
        # stand well above the interpreter's 5 ms switch interval; a trade that held the GIL
        # would pause this thread for its whole length, above half of it.
        trades = 3
        result = {}
        longest = run_watching_this_thread(
            lambda: [roeopt.isp_trade(config("power-case-b.yaml")) for _ in range(trades)][-1], result)
        got = result["value"]
        self.assertEqual(sorted(got), sorted(expected))
        # time_s: the trade's wall-clock time, the only field two runs may disagree on.
        self.assertEqual({k: v for k, v in got.items() if k != "time_s"},
                         {k: v for k, v in expected.items() if k != "time_s"})
        self.assertEqual(got["status"], "converged")
        self.assertGreater(len(got["curve"]), 3)
        self.assertGreater(result["seconds"], 0.1, "the trades should take a while for the GIL check to mean anything")
        self.assertLess(longest, 0.5 * result["seconds"] / trades)
        self.assertTrue(roeopt.isp_trade.__doc__ and "isp-trade" in roeopt.isp_trade.__doc__)
        self.assertIn("isp_trade", roeopt.__all__)

    def test_power_and_range_as_the_flags(self):
        # power_W and isp as --power and --isp (case B without power, its efficiency set).
        sets = {"deputy.efficiency": 0.6, "deputy.specific_mass_kg_per_W": 0.01}
        code, expected = cli_json("isp-trade", config("case-b-planar-12.7.yaml"), "--power", "300", "--isp",
                                  "600:3000", "--set", "deputy.efficiency=0.6", "--set",
                                  "deputy.specific_mass_kg_per_W=0.01")
        self.assertEqual(code, 0)
        got = roeopt.isp_trade(config("case-b-planar-12.7.yaml"), power_W=300, isp=(600, 3000), set=sets)
        self.assertEqual({k: v for k, v in got.items() if k != "time_s"},
                         {k: v for k, v in expected.items() if k != "time_s"})
        self.assertEqual(got["power_W"], 300)
        # The grid's low end is 600 s up to the rounding of its log spacing.
        self.assertAlmostEqual(min(p["isp_s"] for p in got["curve"]), 600, delta=1e-9)

    def test_no_power_same_message_as_cli(self):
        done = subprocess.run([BINARY, "isp-trade", config("case-b-planar-12.7.yaml"), "--json"],
                              capture_output=True, text=True)
        self.assertEqual(done.returncode, 65)
        with self.assertRaises(roeopt.ConfigError) as caught:
            roeopt.isp_trade(config("case-b-planar-12.7.yaml"))
        self.assertEqual(str(caught.exception), done.stderr.strip())
        self.assertEqual(caught.exception.key, "deputy.power_W")
        self.assertEqual(caught.exception.line, 0)
        # A bad range or power: ValueError (the CLI's usage error), not a ConfigError.
        for bad in ((900,), (900, 300), (0, 300), (300, float("inf"))):
            with self.subTest(isp=bad), self.assertRaises(ValueError) as caught:
                roeopt.isp_trade(config("power-case-b.yaml"), isp=bad)
            self.assertIs(type(caught.exception), ValueError)
            self.assertIn("0 < lo < hi", str(caught.exception))
        with self.assertRaises(ValueError) as caught:
            roeopt.isp_trade(config("power-case-b.yaml"), power_W=-1)
        self.assertIs(type(caught.exception), ValueError)


class Sweeps(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.work = tempfile.mkdtemp(prefix="roeopt-py-sweep-")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.work, ignore_errors=True)

    def test_smoke_sweep_and_open_table(self):
        out = os.path.join(self.work, "smoke.h5")
        path = roeopt.sweep(os.path.join(SOURCE, "sweeps", "smoke.yaml"), out=out, threads=2)
        self.assertEqual(path, out)
        cli = os.path.join(self.work, "smoke-cli.h5")
        subprocess.run([BINARY, "sweep", os.path.join(SOURCE, "sweeps", "smoke.yaml"), "--out", cli, "--threads", "2",
                        "--progress", "none"], check=True, stdout=subprocess.DEVNULL)
        with h5py.File(out, "r") as a, h5py.File(cli, "r") as b:
            for name in a["points"]:
                if name != "solve_time_s":
                    np.testing.assert_array_equal(a["points"][name][()], b["points"][name][()], err_msg=name)
        ds = roeopt.open_table(out)
        self.assertEqual(dict(ds.delta_v_mps.sizes), {"delta_a_m": 2, "delta_dlambda_m": 3})
        status = ds["status"]
        self.assertEqual(status.attrs["flag_meanings"], "converged infeasible failed")
        self.assertEqual(int(status.sel(delta_a_m=0, delta_dlambda_m=30000)), 1)  # infeasible
        self.assertEqual(float(ds["delta_v_mps"].sel(delta_a_m=0, delta_dlambda_m=0)), 0.0)  # free drift
        self.assertTrue(math.isnan(float(ds["delta_v_mps"].sel(delta_a_m=0, delta_dlambda_m=30000))))
        ds.close()

    def test_sweep_dict_resume_and_errors(self):
        spec = {"base": os.path.join(CONFIGS, "case-b-planar-25.4.yaml"),
                "axes": [{"name": "deputy.thrust_N", "values": [0.01, 0.035, 0.07]}]}
        out = os.path.join(self.work, "dict.h5")
        self.assertEqual(roeopt.sweep(spec, out=out, threads=1), out)
        ds = roeopt.open_table(out)
        self.assertEqual(list(ds["status"].values), [1, 0, 0])
        ds.close()
        mtime = os.stat(out).st_mtime_ns
        self.assertEqual(roeopt.sweep(spec, out=out, resume=True), out)  # complete: nothing to do
        self.assertEqual(os.stat(out).st_mtime_ns, mtime)
        # A journal left by an interrupted run: the CLI's usage error, unless resume=True.
        open(out + ".journal", "w").close()
        with self.assertRaisesRegex(RuntimeError, "--resume"):
            roeopt.sweep(spec, out=out)
        os.remove(out + ".journal")

    def test_sweep_resume_with_threads_alive(self):
        # resume=True reads the finished table in a separate process, spawned (posix_spawn
        # of the roeopt executable), never forked from this interpreter while its threads
        # run: a forked child of a threaded host could deadlock in malloc or HDF5.
        spec = {"base": os.path.join(CONFIGS, "case-b-planar-25.4.yaml"),
                "axes": [{"name": "deputy.thrust_N", "values": [0.035, 0.07]}]}
        out = os.path.join(self.work, "threads.h5")
        self.assertEqual(roeopt.sweep(spec, out=out, threads=2), out)
        stop = threading.Event()
        lock = threading.Lock()

        def churn():
            while not stop.is_set():
                with lock:
                    _ = [bytearray(1000) for _ in range(100)]

        workers = [threading.Thread(target=churn) for _ in range(4)]
        for w in workers:
            w.start()
        try:
            for _ in range(5):
                self.assertEqual(roeopt.sweep(spec, out=out, resume=True, threads=2), out)
            # A file on which HDF5 itself crashes: refused, naming it, and this process lives on.
            hostile = os.path.join(self.work, "hostile.h5")
            shutil.copy(os.path.join(SOURCE, "tests", "fuzz", "hdf5-bugs",
                                     "bus-in-H5T__bit_copy-schema3-table.h5"), hostile)
            with self.assertRaisesRegex(Exception, "hostile.h5"):
                roeopt.sweep(spec, out=hostile, resume=True)
        finally:
            stop.set()
            for w in workers:
                w.join()
        self.assertTrue(all(not w.is_alive() for w in workers))

    def test_bad_sweep(self):
        spec = {"base": os.path.join(CONFIGS, "case-b-planar-25.4.yaml"),
                "axes": [{"name": "deputy.thrust_n", "values": [0.01]}]}
        with self.assertRaises(roeopt.ConfigError) as caught:
            roeopt.sweep(spec, out=os.path.join(self.work, "bad.h5"))
        self.assertIn("thrust_n", str(caught.exception))

    def test_open_table_errors(self):
        spec = {"base": os.path.join(CONFIGS, "case-b-planar-25.4.yaml"),
                "axes": [{"name": "deputy.thrust_N", "values": [0.035, 0.07]}]}
        sweep_file = os.path.join(self.work, "shard.yaml")
        with open(sweep_file, "w") as f:
            json.dump(spec, f)
        shard = os.path.join(self.work, "shard-1.h5")
        subprocess.run([BINARY, "sweep", sweep_file, "--out", shard, "--shard", "1/2", "--progress", "none"],
                       check=True, stdout=subprocess.DEVNULL)
        with self.assertRaisesRegex(ValueError, "shard"):
            roeopt.open_table(shard)
        # Without xarray: a clear ImportError.
        code = ("import sys; sys.modules['xarray'] = None\nimport roeopt\n"
                "try:\n    roeopt.open_table('x.h5')\nexcept ImportError as e:\n    print(e)\n")
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
        self.assertIn("needs xarray", done.stdout)


if __name__ == "__main__":
    unittest.main()
