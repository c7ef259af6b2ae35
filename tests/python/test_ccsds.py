"""The flight-dynamics exports (`roeopt solve --burns/--opm/--oem`, `roeopt export`,
`roeopt.solve(..., burns=, opm=, oem=)`) read back by an independent KVN parser.

Nothing here shares code with roeopt's writers: the parser follows the KVN rules of
CCSDS 502.0-B-3 (sec. 7: KEYWORD = value [units], COMMENT lines, blank lines; the OEM's
META_START/META_STOP and its data lines), the CSV is read with Python's csv module, and
the deputy's state at the epoch is recomputed from the chief's elements and the initial
ROE by this file's own two-body formulas (model.md sec. 2).

Run by ctest (`python`) with Debian's /usr/bin/python3; needs ROEOPT_BINARY and
ROEOPT_SOURCE_DIR (PYTHONPATH=<build>/python for the module test)."""
import csv
import datetime
import json
import math
import os
import re
import subprocess
import tempfile
import unittest

BINARY = os.path.abspath(os.environ.get("ROEOPT_BINARY", "build/roeopt"))
SOURCE = os.path.abspath(os.environ.get("ROEOPT_SOURCE_DIR", "."))
CONFIGS = os.path.join(SOURCE, "configs")
EPOCH = "2027-03-20T12:00:00Z"
MU = 3.986004418e14  # must be roeopt's constants::mu_earth for the state check below

# 1e-9 relative: the sums are of a dozen doubles each computed to rounding (the
# issue's tolerance); the figures are printed with 16 significant digits.
REL = 1e-9

KVN_LINE = re.compile(r"^([A-Z0-9_]+)\s*=\s*(.*?)\s*(?:\[([^\]]*)\])?\s*$")


def parse_kvn(text):
    """[(keyword, value, units)] of a KVN message, COMMENT and blank lines skipped; the
    OEM's META_START / META_STOP as keywords with value None, its data lines as
    ('DATA', [fields], None)."""
    out = []
    for number, line in enumerate(text.split("\n"), 1):
        if len(line) > 255:  # 502.0-B-3 sec. 7.3
            raise ValueError("line %d longer than 255 characters" % number)
        stripped = line.strip()
        if not stripped or stripped.startswith("COMMENT"):
            continue
        if stripped in ("META_START", "META_STOP"):
            out.append((stripped, None, None))
            continue
        m = KVN_LINE.match(stripped)
        if m:
            out.append((m.group(1), m.group(2), m.group(3)))
            continue
        fields = stripped.split()
        if len(fields) == 7:
            out.append(("DATA", fields, None))
            continue
        raise ValueError("line %d is neither KVN nor a data line: %r" % (number, line))
    return out


def ccsds_time(text):
    """A CCSDS ASCII time (YYYY-MM-DDThh:mm:ss[.f...][Z]) as a datetime (UTC)."""
    m = re.match(r"^(\d{4})-(\d{2})-(\d{2})T(\d{2}):(\d{2}):(\d{2})(\.\d+)?Z?$", text)
    if not m:
        raise ValueError("not a CCSDS time: %r" % text)
    y, mo, d, h, mi, s = (int(g) for g in m.groups()[:6])
    frac = float(m.group(7)) if m.group(7) else 0.0
    return datetime.datetime(y, mo, d, h, mi, s, tzinfo=datetime.timezone.utc) + datetime.timedelta(seconds=frac)


def seconds_from_epoch(text):
    return (ccsds_time(text) - ccsds_time(EPOCH)).total_seconds()


def kepler_to_cartesian(a, e, i, raan, argp, mean_anomaly):
    E = mean_anomaly
    for _ in range(50):
        E -= (E - e * math.sin(E) - mean_anomaly) / (1 - e * math.cos(E))
    nu = 2 * math.atan2(math.sqrt(1 + e) * math.sin(E / 2), math.sqrt(1 - e) * math.cos(E / 2))
    p = a * (1 - e * e)
    r = p / (1 + e * math.cos(nu))
    rp = (r * math.cos(nu), r * math.sin(nu), 0.0)
    vp = (-math.sqrt(MU / p) * math.sin(nu), math.sqrt(MU / p) * (e + math.cos(nu)), 0.0)
    co, so, ci, si, cw, sw = math.cos(raan), math.sin(raan), math.cos(i), math.sin(i), math.cos(argp), math.sin(argp)
    rot = ((co * cw - so * sw * ci, -co * sw - so * cw * ci, so * si),
           (so * cw + co * sw * ci, -so * sw + co * cw * ci, -co * si),
           (sw * si, cw * si, ci))
    apply = lambda v: tuple(sum(rot[k][j] * v[j] for j in range(3)) for k in range(3))
    return apply(rp), apply(vp)


def deputy_state(chief, roe):
    """The deputy's two-body state from the chief's elements (km, deg) and a_c * ROE [m]
    (model.md sec. 2 inverted)."""
    a = chief["semi_major_axis_km"] * 1e3
    e, i = chief.get("eccentricity", 0.0), math.radians(chief.get("inclination_deg", 0.0))
    raan, w = math.radians(chief.get("raan_deg", 0.0)), math.radians(chief.get("arg_perigee_deg", 0.0))
    M = math.radians(chief.get("mean_anomaly_deg", 0.0))
    da, dl, dex, dey, dix, diy = (x / a for x in roe)
    ad = a * (1 + da)
    id_ = i + dix
    raand = raan + diy / math.sin(i)
    ex, ey = e * math.cos(w) + dex, e * math.sin(w) + dey
    ed = math.hypot(ex, ey)
    wd = math.atan2(ey, ex) if ed > 0 else 0.0
    thetad = (w + M) + dl - (raand - raan) * math.cos(i)
    return kepler_to_cartesian(ad, ed, id_, raand, wd, thetad - wd)


def run(*args):
    return subprocess.run([BINARY, *args], capture_output=True, text=True)


class exports(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.work = tempfile.TemporaryDirectory()
        w = cls.work.name
        cls.paths = {k: os.path.join(w, "c." + k) for k in ("csv", "opm", "oem")}
        done = run("solve", os.path.join(CONFIGS, "case-c-3d-25.4.yaml"), "--set", "epoch=" + EPOCH,
                   "--set", "output.oem_step_s=300", "--json", "--burns", cls.paths["csv"],
                   "--opm", cls.paths["opm"], "--oem", cls.paths["oem"])
        if done.returncode != 0:
            raise AssertionError("roeopt solve failed: %s" % done.stderr)
        cls.result = json.loads(done.stdout)
        with open(cls.paths["csv"]) as f:
            cls.rows = list(csv.DictReader(f))
        with open(cls.paths["opm"]) as f:
            cls.opm = parse_kvn(f.read())
        with open(cls.paths["oem"]) as f:
            cls.oem = parse_kvn(f.read())

    @classmethod
    def tearDownClass(cls):
        cls.work.cleanup()

    def test_burn_table_sums(self):
        r = self.result
        self.assertEqual(len(self.rows), r["burn_arcs"])
        self.assertEqual([[float(b["start_s"]), float(b["end_s"])] for b in self.rows], r["burns_s"])
        total = sum(float(b["duration_s"]) for b in self.rows)
        self.assertAlmostEqual(total / r["burn_time_s"], 1.0, delta=REL)
        spent = sum(float(b["mass_before_kg"]) - float(b["mass_after_kg"]) for b in self.rows)
        self.assertAlmostEqual(spent / r["propellant_kg"], 1.0, delta=REL)
        dv = sum(float(b["dv_mps"]) for b in self.rows)
        self.assertAlmostEqual(dv / r["delta_v_mps"], 1.0, delta=REL)
        for b in self.rows:
            vector = math.sqrt(sum(float(b[k]) ** 2 for k in ("dv_r_mps", "dv_t_mps", "dv_n_mps")))
            self.assertLessEqual(vector, float(b["dv_mps"]) * (1 + 1e-12))
            # The burns of case C turn by a few degrees at most: the vector is nearly dv.
            self.assertGreater(vector, 0.95 * float(b["dv_mps"]))
            self.assertAlmostEqual(seconds_from_epoch(b["start_utc"]), float(b["start_s"]), delta=1e-6)
            self.assertAlmostEqual(seconds_from_epoch(b["end_utc"]), float(b["end_s"]), delta=1e-6)

    def test_opm_structure_and_values(self):
        keys = [k for k, _, _ in self.opm]
        self.assertEqual(keys[0], "CCSDS_OPM_VERS")
        self.assertEqual(keys[1:3], ["CREATION_DATE", "ORIGINATOR"])
        self.assertEqual(keys[3:8], ["OBJECT_NAME", "OBJECT_ID", "CENTER_NAME", "REF_FRAME", "TIME_SYSTEM"])
        value = {}
        for k, v, _ in self.opm:
            value.setdefault(k, []).append(v)
        self.assertEqual(value["CENTER_NAME"], ["EARTH"])
        self.assertEqual(value["REF_FRAME"], ["EME2000"])
        self.assertEqual(value["TIME_SYSTEM"], ["UTC"])
        self.assertEqual(ccsds_time(value["EPOCH"][0]), ccsds_time(EPOCH))
        self.assertEqual(keys[8:15], ["EPOCH", "X", "Y", "Z", "X_DOT", "Y_DOT", "Z_DOT"])
        self.assertAlmostEqual(float(value["MASS"][0]), self.result["mass_kg"], delta=1e-12)
        # The deputy's state from this file's own two-body map (two-body truth = keplerian plan).
        import yaml  # (Debian's python3-yaml)
        with open(os.path.join(CONFIGS, "case-c-3d-25.4.yaml")) as f:
            cfg = yaml.safe_load(f)
        r, v = deputy_state(cfg["chief"], cfg["maneuver"]["roe_initial_m"])
        state = [float(value[k][0]) for k in ("X", "Y", "Z", "X_DOT", "Y_DOT", "Z_DOT")]
        for k in range(3):
            self.assertAlmostEqual(state[k], r[k] / 1e3, delta=1e-9)  # 1 micrometre
            self.assertAlmostEqual(state[3 + k], v[k] / 1e3, delta=1e-12)  # 1 nm/s
        # Maneuvers: the keyword order of every block, and its values against the table.
        block = ["MAN_EPOCH_IGNITION", "MAN_DURATION", "MAN_DELTA_MASS", "MAN_REF_FRAME",
                 "MAN_DV_1", "MAN_DV_2", "MAN_DV_3"]
        start = keys.index("MAN_EPOCH_IGNITION")
        self.assertEqual(keys[start - 1], "MASS")
        blocks = [keys[start + 7 * j:start + 7 * (j + 1)] for j in range(len(self.rows))]
        self.assertEqual(blocks, [block] * len(self.rows))
        self.assertEqual(len(keys), start + 7 * len(self.rows))
        units = {k: u for k, _, u in self.opm}
        self.assertEqual(units["MAN_DV_1"], "km/s")
        self.assertEqual(units["X"], "km")
        self.assertEqual(units["MAN_DURATION"], "s")
        self.assertEqual(units["MAN_DELTA_MASS"], "kg")
        total_duration = total_mass = 0.0
        for j, b in enumerate(self.rows):
            self.assertAlmostEqual(seconds_from_epoch(value["MAN_EPOCH_IGNITION"][j]), float(b["start_s"]), delta=1e-6)
            duration = float(value["MAN_DURATION"][j])
            self.assertAlmostEqual(duration / float(b["duration_s"]), 1.0, delta=1e-14)
            dm = float(value["MAN_DELTA_MASS"][j])
            self.assertLess(dm, 0.0)
            self.assertEqual(value["MAN_REF_FRAME"][j], "RTN")
            for k, col in enumerate(("dv_r_mps", "dv_t_mps", "dv_n_mps")):
                man = float(value["MAN_DV_%d" % (k + 1)][j]) * 1e3
                self.assertAlmostEqual(man, float(b[col]), delta=1e-14 * float(b["dv_mps"]) + 1e-18)
            total_duration += duration
            total_mass += dm
        self.assertAlmostEqual(total_duration / self.result["burn_time_s"], 1.0, delta=REL)
        self.assertAlmostEqual(-total_mass / self.result["propellant_kg"], 1.0, delta=REL)

    def test_oem_structure_and_values(self):
        keys = [k for k, _, _ in self.oem]
        self.assertEqual(keys[:3], ["CCSDS_OEM_VERS", "CREATION_DATE", "ORIGINATOR"])
        meta = keys.index("META_START")
        stop = keys.index("META_STOP")
        self.assertEqual(keys[meta + 1:stop], ["OBJECT_NAME", "OBJECT_ID", "CENTER_NAME", "REF_FRAME",
                                               "TIME_SYSTEM", "START_TIME", "STOP_TIME"])
        value = {k: v for k, v, _ in self.oem if k != "DATA"}
        data = [v for k, v, _ in self.oem if k == "DATA"]
        self.assertTrue(all(k == "DATA" for k in keys[stop + 1:]))
        tf = self.result["duration_s"]
        self.assertEqual(len(data), math.floor(tf / 300) + 2)  # every 300 s, and tf
        times = [seconds_from_epoch(d[0]) for d in data]
        self.assertAlmostEqual(times[0], 0.0, delta=1e-6)
        self.assertAlmostEqual(times[-1], tf, delta=1e-6)
        self.assertEqual(ccsds_time(value["START_TIME"]), ccsds_time(data[0][0]))
        self.assertEqual(ccsds_time(value["STOP_TIME"]), ccsds_time(data[-1][0]))
        self.assertTrue(all(b > a for a, b in zip(times, times[1:])))
        # The first line is the OPM's state (the same map at t = 0).
        opm = {k: v for k, v, _ in self.opm}
        first = [float(x) for x in data[0][1:]]
        for k, key in enumerate(("X", "Y", "Z", "X_DOT", "Y_DOT", "Z_DOT")):
            self.assertAlmostEqual(first[k], float(opm[key]), delta=1e-12 * max(1.0, abs(float(opm[key]))))
        # Every state is on an orbit near the chief's (7121 km, 7.48 km/s).
        for d in data:
            r = math.sqrt(sum(float(x) ** 2 for x in d[1:4]))
            v = math.sqrt(sum(float(x) ** 2 for x in d[4:7]))
            self.assertAlmostEqual(r, 7121.0, delta=20.0)
            self.assertAlmostEqual(v, math.sqrt(MU / 7121e3) / 1e3, delta=0.02)

    def test_truth_oem_follows_the_flight(self):
        with tempfile.TemporaryDirectory() as w:
            oem = os.path.join(w, "t.oem")
            done = run("solve", os.path.join(CONFIGS, "case-c-3d-25.4.yaml"), "--set", "epoch=" + EPOCH,
                       "--truth", "two-body", "--json", "--oem", oem)
            self.assertEqual(done.returncode, 0, done.stderr)
            with open(oem) as f:
                lines = parse_kvn(f.read())
            data = [v for k, v, _ in lines if k == "DATA"]
            plain = [v for k, v, _ in self.oem if k == "DATA"]
            self.assertEqual(len(data), math.floor(self.result["duration_s"] / 60) + 2)  # default 60 s step
            # Same start; at tf the flight and the plan differ by the truth miss (metres).
            for k in range(1, 7):
                self.assertAlmostEqual(float(data[0][k]), float(plain[0][k]), delta=1e-9)
            miss_km = math.sqrt(sum((float(data[-1][k]) - float(plain[-1][k])) ** 2 for k in range(1, 4)))
            self.assertLess(miss_km, 0.05)

    def test_no_epoch_is_refused(self):
        with tempfile.TemporaryDirectory() as w:
            for flag in ("--burns", "--opm", "--oem"):
                out = os.path.join(w, "x")
                done = run("solve", os.path.join(CONFIGS, "case-c-3d-25.4.yaml"), flag, out)
                self.assertEqual(done.returncode, 65, done.stderr)
                # The file and the key it lacks, with no line (the key is absent), the flag
                # and the rule.
                self.assertIn("case-c-3d-25.4.yaml: key 'epoch': " + flag + " needs an epoch", done.stderr)
                self.assertFalse(os.path.exists(out))
            # Two exports: the rule names both, its verb agreeing.
            opm, oem = os.path.join(w, "y.opm"), os.path.join(w, "y.oem")
            done = run("solve", os.path.join(CONFIGS, "case-c-3d-25.4.yaml"), "--opm", opm, "--oem", oem)
            self.assertEqual(done.returncode, 65, done.stderr)
            self.assertIn("key 'epoch': --opm, --oem need an epoch", done.stderr)
            self.assertFalse(os.path.exists(opm) or os.path.exists(oem))



class fixed_steering_exports(unittest.TestCase):
    """A fixed-steered plan (the rephasing case 5 m from the free drift under a 60-s
    minimum on-time, 3-D with an inclination change): its burn table's rows are the
    burns of min_burn_s with the fixed angles as their mean angles, its RTN vectors of
    norm dv_mps along u(alpha, beta), and the OPM's maneuvers those vectors."""

    @classmethod
    def setUpClass(cls):
        cls.work = tempfile.TemporaryDirectory()
        w = cls.work.name
        cls.paths = {k: os.path.join(w, "f." + k) for k in ("csv", "opm")}
        done = run("solve", os.path.join(CONFIGS, "rephasing-750km.yaml"), "--set", "epoch=" + EPOCH,
                   "--set", "maneuver.roe_initial_m=[100, 0, 0, 0, 0, 0]",
                   "--set", "maneuver.roe_final_m=[100, -1880, 0, 0, 0.5, 0]",
                   "--set", "operations.min_burn_s=60", "--set", "operations.min_coast_s=300",
                   "--json", "--burns", cls.paths["csv"], "--opm", cls.paths["opm"])
        if done.returncode != 0:
            raise AssertionError("roeopt solve failed: %s" % done.stderr)
        cls.result = json.loads(done.stdout)
        with open(cls.paths["csv"]) as f:
            cls.rows = list(csv.DictReader(f))
        with open(cls.paths["opm"]) as f:
            cls.opm = parse_kvn(f.read())

    @classmethod
    def tearDownClass(cls):
        cls.work.cleanup()

    def test_rows_follow_the_fixed_directions(self):
        r = self.result
        o = r["operations"]
        self.assertEqual(r["status"], "converged")
        self.assertEqual(o["steering"], "fixed_per_burn")
        self.assertEqual(len(self.rows), len(o["fixed_alpha_deg"]))
        self.assertEqual(len(self.rows), r["burn_arcs"])
        for b, alpha, beta in zip(self.rows, o["fixed_alpha_deg"], o["fixed_beta_deg"]):
            self.assertAlmostEqual(float(b["duration_s"]), o["fixed_burn_s"], delta=1e-6)
            # The mean angles are the fixed ones (the table prints 16 digits).
            self.assertAlmostEqual(float(b["mean_alpha_deg"]), alpha, delta=1e-9)
            self.assertAlmostEqual(float(b["mean_beta_deg"]), beta, delta=1e-9)
            a, e = math.radians(alpha), math.radians(beta)
            u = (math.sin(a) * math.cos(e), math.cos(a) * math.cos(e), math.sin(e))
            dv = float(b["dv_mps"])
            # A fixed direction at full thrust: the vector is dv u (1e-9 relative: dv is
            # c ln of masses that differ by 2.8e-4 kg of 350, their ulp 2e-10 of it).
            for k, col in enumerate(("dv_r_mps", "dv_t_mps", "dv_n_mps")):
                self.assertAlmostEqual(float(b[col]), dv * u[k], delta=1e-9 * dv)
        dv = sum(float(b["dv_mps"]) for b in self.rows)
        self.assertAlmostEqual(dv / r["delta_v_mps"], 1.0, delta=REL)

    def test_opm_maneuvers_are_the_burns_vectors(self):
        value = {}
        for k, v, _ in self.opm:
            value.setdefault(k, []).append(v)
        self.assertEqual(len(value["MAN_DV_1"]), len(self.rows))
        for j, b in enumerate(self.rows):
            self.assertAlmostEqual(float(value["MAN_DURATION"][j]), float(b["duration_s"]), delta=1e-12)
            for k, col in enumerate(("dv_r_mps", "dv_t_mps", "dv_n_mps")):
                man = float(value["MAN_DV_%d" % (k + 1)][j]) * 1e3
                self.assertAlmostEqual(man, float(b[col]), delta=1e-14 * float(b["dv_mps"]) + 1e-18)


class table_export(unittest.TestCase):
    """`roeopt export TABLE --point N` against the table's own figures."""

    def test_point_of_a_sweep(self):
        import h5py
        with tempfile.TemporaryDirectory() as w:
            sweep = os.path.join(w, "s.yaml")
            with open(sweep, "w") as f:
                f.write("base: %s\naxes:\n  - name: delta_dlambda_m\n    values: [500, 1000]\noutput: %s\n"
                        % (os.path.join(CONFIGS, "rephasing-750km.yaml"), os.path.join(w, "t.h5")))
            done = run("sweep", sweep)
            self.assertEqual(done.returncode, 0, done.stderr)
            with h5py.File(os.path.join(w, "t.h5")) as t:
                dv = t["points/delta_v_mps"][()]
                burn_time = t["points/burn_time_s"][()]
                propellant = t["points/propellant_kg"][()]
            for point in (0, 1):
                opm, burns = os.path.join(w, "p%d.opm" % point), os.path.join(w, "p%d.csv" % point)
                done = run("export", os.path.join(w, "t.h5"), "--point", str(point), "--epoch", EPOCH,
                           "--opm", opm, "--burns", burns)
                self.assertEqual(done.returncode, 0, done.stderr)
                with open(opm) as f:
                    kvn = parse_kvn(f.read())
                durations = [float(v) for k, v, _ in kvn if k == "MAN_DURATION"]
                masses = [float(v) for k, v, _ in kvn if k == "MAN_DELTA_MASS"]
                self.assertAlmostEqual(sum(durations) / burn_time[point], 1.0, delta=REL)
                self.assertAlmostEqual(-sum(masses) / propellant[point], 1.0, delta=REL)
                with open(burns) as f:
                    rows = list(csv.DictReader(f))
                self.assertAlmostEqual(sum(float(b["dv_mps"]) for b in rows) / dv[point], 1.0, delta=REL)
            # Without an epoch (the base has none): exit 65, nothing written.
            out = os.path.join(w, "none.opm")
            done = run("export", os.path.join(w, "t.h5"), "--point", "0", "--opm", out)
            self.assertEqual(done.returncode, 65, done.stderr)
            self.assertFalse(os.path.exists(out))

    def test_from_python(self):
        try:
            import roeopt
        except ImportError as e:  # the module test (tests/python/test_module.py) requires it
            self.skipTest("no roeopt module on PYTHONPATH: %s" % e)
        with tempfile.TemporaryDirectory() as w:
            opm = os.path.join(w, "py.opm")
            r = roeopt.solve(os.path.join(CONFIGS, "case-c-3d-25.4.yaml"), set={"epoch": EPOCH}, opm=opm,
                             trajectory=False)
            with open(opm) as f:
                kvn = parse_kvn(f.read())
            durations = [float(v) for k, v, _ in kvn if k == "MAN_DURATION"]
            self.assertAlmostEqual(sum(durations) / r.to_dict()["burn_time_s"], 1.0, delta=REL)
            with self.assertRaises(roeopt.ConfigError):
                roeopt.solve(os.path.join(CONFIGS, "case-c-3d-25.4.yaml"), opm=os.path.join(w, "x.opm"))
            self.assertFalse(os.path.exists(os.path.join(w, "x.opm")))
            # A sweep point from Python: the same file as `roeopt export` writes.
            table = os.path.join(w, "t.h5")
            roeopt.sweep({"base": os.path.join(CONFIGS, "rephasing-750km.yaml"),
                          "axes": [{"name": "delta_dlambda_m", "values": [500, 1000]}]}, out=table)
            py_csv, cli_csv = os.path.join(w, "py.csv"), os.path.join(w, "cli.csv")
            roeopt.export(table, 1, burns=py_csv, epoch=EPOCH)
            done = run("export", table, "--point", "1", "--epoch", EPOCH, "--burns", cli_csv)
            self.assertEqual(done.returncode, 0, done.stderr)
            with open(py_csv) as a, open(cli_csv) as b:
                self.assertEqual(a.read(), b.read())
            with self.assertRaises(roeopt.ConfigError):
                roeopt.export(table, 1, opm=os.path.join(w, "y.opm"))
            with self.assertRaises(ValueError):
                roeopt.export(table, 7, opm=os.path.join(w, "y.opm"), epoch=EPOCH)


if __name__ == "__main__":
    unittest.main()
