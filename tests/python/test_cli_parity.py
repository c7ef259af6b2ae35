"""Python gives exactly what the CLI gives: `roeopt.solve(...).to_dict()` against
`roeopt solve --json` on every shipped config, plain and flown in J2 truth with
refinement, and `roeopt.sweep` against `roeopt sweep`, plain and with the truth check.

Run by ctest (`python`) with Debian's /usr/bin/python3; needs ROEOPT_BINARY,
ROEOPT_SOURCE_DIR and PYTHONPATH=<build>/python."""
import glob
import json
import os
import shutil
import subprocess
import tempfile
import unittest

import h5py
import numpy as np
import yaml

import roeopt

BINARY = os.path.abspath(os.environ.get("ROEOPT_BINARY", "build/roeopt"))
SOURCE = os.path.abspath(os.environ.get("ROEOPT_SOURCE_DIR", "."))
CONFIGS = sorted(glob.glob(os.path.join(SOURCE, "configs", "*.yaml")))
# Wall-clock figures: the only fields two runs of one solve may disagree on.
TIMING = {"solve_time_s"}
TRUTH_TIMING = {"elapsed_s"}


def comparable(fields):
    out = {k: v for k, v in fields.items() if k not in TIMING}
    if isinstance(out.get("truth"), dict):
        out["truth"] = {k: v for k, v in out["truth"].items() if k not in TRUTH_TIMING}
    return out


def truth_model(config_path):
    """j2, except on an equatorial chief, where j2 truth is refused (its mean/osculating
    map is singular there): two-body."""
    with open(config_path) as f:
        inclination = yaml.safe_load(f)["chief"].get("inclination_deg", 0)
    return "two-body" if inclination in (0, 180) else "j2"


def cli_solve(path, *flags):
    done = subprocess.run([BINARY, "solve", path, *flags, "--json"], capture_output=True, text=True)
    return json.loads(done.stdout)


class SolveParity(unittest.TestCase):
    def test_every_config_plain_and_with_truth(self):
        self.assertGreaterEqual(len(CONFIGS), 10)
        for path in CONFIGS:
            name = os.path.basename(path)
            with self.subTest(config=name, truth=None):
                self.assertEqual(comparable(roeopt.solve(path, trajectory=False).to_dict()),
                                 comparable(cli_solve(path)))
            model = truth_model(path)
            with self.subTest(config=name, truth=model + " refine"):
                expected = cli_solve(path, "--truth", model, "--refine")
                got = roeopt.solve(path, truth={"model": model, "refine": True}, trajectory=False).to_dict()
                self.assertEqual(comparable(got), comparable(expected))
                if expected["status"] == "converged":
                    self.assertIsNotNone(got["truth"])
                    self.assertGreater(got["truth"]["refine_iterations"], 0)

    def test_operations_paths(self):
        # The burn constraints' searches, which no shipped config takes and whose outcome
        # the last bits of their arithmetic decide where a Newton solve wanders (README,
        # "Flyable plans"): fixed steering's free length (case C 25.4 under min_burn_s
        # 1000; a module left from before a change of its descent ended on another start,
        # its switch times 1e-8 s off and 506 iterations against 395), burns held at
        # min_burn_s (case B 25.4 under 900) and the primer-steered active set (case B
        # 12.7 under min_coast_s 3300).
        for name, limit in (("case-c-3d-25.4.yaml", "operations.min_burn_s=1000"),
                            ("case-b-planar-25.4.yaml", "operations.min_burn_s=900"),
                            ("case-b-planar-12.7.yaml", "operations.min_coast_s=3300")):
            path = os.path.join(SOURCE, "configs", name)
            with self.subTest(config=name, limit=limit):
                expected = cli_solve(path, "--set", limit)
                self.assertEqual(expected["status"], "converged")
                got = roeopt.solve(path, set=[limit], trajectory=False).to_dict()
                self.assertEqual(comparable(got), comparable(expected))

    def test_truth_block_in_the_config_file(self):
        work = tempfile.mkdtemp(prefix="roeopt-py-parity-")
        try:
            path = os.path.join(work, "c.yaml")
            with open(os.path.join(SOURCE, "configs", "case-c-3d-12.7.yaml")) as f:
                text = f.read()
            with open(path, "w") as f:
                f.write(text + "truth:\n  model: two-body\n")
            got = roeopt.solve(path, trajectory=False).to_dict()
            self.assertEqual(got["truth"]["model"], "two-body")
            self.assertEqual(comparable(got), comparable(cli_solve(path)))
        finally:
            shutil.rmtree(work)


class SweepParity(unittest.TestCase):
    # Two of the shipped sweeps, smoke (6 points: converged, free drift, infeasible) and
    # thrust-trade-2d (61 points across the minimum thrust), solved whole: the rephasing
    # and overnight maps (6601 and 40401 points) run the same runner on the same kind of
    # point and would add a minute of solving without a case these two lack.
    SWEEPS = ["smoke.yaml", "thrust-trade-2d.yaml"]

    @classmethod
    def setUpClass(cls):
        cls.work = tempfile.mkdtemp(prefix="roeopt-py-parity-sweep-")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.work, ignore_errors=True)

    def assert_same_table(self, a_path, b_path):
        with h5py.File(a_path, "r") as a, h5py.File(b_path, "r") as b:
            self.assertEqual(sorted(a["points"]), sorted(b["points"]))
            for name in a["points"]:
                if name != "solve_time_s":
                    np.testing.assert_array_equal(a["points"][name][()], b["points"][name][()], err_msg=name)

    def test_sweeps_plain_and_with_truth(self):
        for sweep in self.SWEEPS:
            path = os.path.join(SOURCE, "sweeps", sweep)
            with open(path) as f:
                model = truth_model(os.path.join(os.path.dirname(path), yaml.safe_load(f)["base"]))
            for flags, truth in (([], None), (["--truth", model, "--refine"], {"model": model, "refine": True})):
                with self.subTest(sweep=sweep, flags=flags):
                    stem = sweep.replace(".yaml", "") + ("-truth" if truth else "")
                    cli = os.path.join(self.work, stem + "-cli.h5")
                    py = os.path.join(self.work, stem + "-py.h5")
                    subprocess.run([BINARY, "sweep", path, "--out", cli, "--threads", "2", "--progress", "none",
                                    *flags], check=True, stdout=subprocess.DEVNULL)
                    roeopt.sweep(path, out=py, threads=2, truth=truth)
                    self.assert_same_table(py, cli)
                    with h5py.File(py, "r") as f:  # flown: a miss on every converged row
                        converged = f["points"]["status"][()] == 0
                        flown = np.isfinite(f["points"]["truth_terminal_error_m"][()])
                        self.assertTrue(converged.any())
                        np.testing.assert_array_equal(flown, converged if truth else np.zeros_like(flown))


if __name__ == "__main__":
    unittest.main()


class FreeDrift(unittest.TestCase):
    def test_free_drift_is_the_planner_models(self):
        case_b = os.path.join(SOURCE, "configs", "case-b-planar-25.4.yaml")
        # Keplerian: the closed form, dlambda moves by -(3/2) n tf da = -6 pi da over 2 revolutions.
        kepler = roeopt.free_drift(case_b, set={"maneuver.roe_initial_m[0]": 100})
        self.assertAlmostEqual(kepler[1] - (-10000), -6 * np.pi * 100, delta=1e-9)
        # J2: its own drift; a target equal to it needs no thrust in that model.
        j2 = roeopt.free_drift(case_b, set={"model": "j2", "maneuver.roe_initial_m[0]": 100})
        self.assertGreater(abs(j2[1] - kepler[1]), 0.1)
        target = {"model": "j2", "maneuver.roe_initial_m[0]": 100}
        target.update({f"maneuver.roe_final_m[{i}]": j2[i] for i in range(4)})
        r = roeopt.solve(case_b, set=target, trajectory=False)
        self.assertEqual(r.status, "converged")
        self.assertEqual(r.delta_v_mps, 0.0)
        self.assertEqual(r.path, "free_drift")
