#!/usr/bin/env python3
"""How strong is the test suite? Plant plausible one-line mistakes, one at a time, and count
how many the tests catch (issue 11).

Each mutant is applied to a scratch copy of the tree in /tmp (never to the working files),
then the tests run there:

1. the fast subset (everything but the ROS process tests, i.e. the files that start nodes
   through tests/ros_harness.py, the colcon install test and the slow maneuver tests:
   `-x -q`), then, if nothing failed, the slow maneuver tests;
2. only if that passes and the mutant sits in code the ROS tests exercise differently from
   the offline path (the message path, the output frames, the scheduling, the node's
   configuration), the ROS tests, compiled (after the unmutated ROS tests passed once).
   Core-model mutants are not rerun there: the node tests compare the node with the offline
   TireGrid on the same code, so a model mistake changes both sides alike, and the golden
   bag is a regression record, not an independent truth (``--with-bag`` counts it anyway).

The first 51 mutants ("set A") were written before the tests of issue 11 step 3, the 14 of
"set B" after them, the 45 of "set C" (ids ``c-...``) in session 2 before that session's
tests (all held out: what a careful engineer might plausibly get wrong, not tuned to the
tests). First run of the 51 (tests of 1e6d612): 48 caught (94.1 %); the three misses
(INFLPRES for NOMPRES in My, gamma for gamma^2 in My, the sign of the penetration rate)
got tests afterwards, so they are no longer held out. A mutant whose text no longer occurs
exactly once (the code moved on) is reported ``n/a`` and listed at the end: retarget it.

    .venv/bin/python scripts/mutation_check.py            # all mutants (~15-25 min, 2 cores)
    .venv/bin/python scripts/mutation_check.py -k frames  # a subset by id substring
    .venv/bin/python scripts/mutation_check.py --set C    # one held-out set (A, B, C)
    .venv/bin/python scripts/mutation_check.py --list     # print the mutants

Prints one line per mutant (caught / MISSED / n/a, which test caught it) and the caught rate.
The mutants run with NUMBA_DISABLE_JIT=1 (tire_model/jit.py: the very same source as plain
Python), so that no mutant waits for a compile; ``--jit`` compiles each one instead.
"""
from __future__ import annotations

import argparse
import glob
import os
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.path.normpath(os.path.join(ROOT, "..", "shared"))
MF, TR, KI, FR, RX, GR, MS = ("tire_model/magic_formula.py", "tire_model/transient.py",
                              "tire_model/kinematics.py", "tire_model/frames.py",
                              "tire_model/relaxation.py", "tire_model/tire_grid.py",
                              "tire_model/ros/messages.py")
CO = "tire_model/coefficients.py"
BA, VE, NC = "tire_model/batch.py", "tire_model/vertical.py", "tire_model/node_config.py"
# the ROS process tests: every test file that starts nodes through tests/ros_harness.py
# (found, not listed: a new ROS test file must not slip into the fast subset); the colcon
# build-and-install test is never run for a mutant (it checks packaging, minutes per run)
NEVER = ("tests/test_colcon_install.py",)


def _ros_tests(tree: str) -> list[str]:
    out = []
    for f in sorted(glob.glob(os.path.join(tree, "tests", "test_*.py"))):
        if "ros_harness" in open(f, encoding="utf-8").read():
            out.append(os.path.relpath(f, tree))
    return out
JIT = False   # --jit: compile every mutant (minutes each); default: the same source as Python
# the test files in the order they run: quick, independent-truth files first (the rest after)
FIRST = ("tests/test_low_load.py", "tests/test_rig_reversing.py", "tests/test_oracle_extended.py",
         "tests/test_reversing.py", "tests/test_physics_transient.py", "tests/test_hand_calcs.py",
         "tests/test_oracle.py")
ROS_AFFECTED = (GR, MS, NC)   # files whose mistakes the offline comparison cannot see
SLOW = ("tests/test_transient.py::test_report_maneuvers_converge_in_dt",
        "tests/test_transient.py::test_standstill_with_noise_stays_bounded")
# compiled-vs-plain consistency: under a mutant its compiled subprocess may load callers
# cached from other, unchanged modules (numba's cache does not follow calls across files),
# so a disagreement there says nothing about the mistake: not run
NOT_RUN = ("tests/test_compiled.py::test_compiled_equals_plain_python",)
# regression records, not truths: equality with the golden bag (made by the code of its day),
# and the damaged-bag test, whose flipped bits land in other records when any output number
# changes (a "catch" there is the byte layout, not the mistake); run only with --with-bag
REGRESSION = ("tests/test_bag.py::test_golden_bag_regression",
              "tests/test_bag.py::test_readme_sequence_gives_no_false_alarm",
              "tests/test_cosim_replay.py::test_lockstep_replay_equals_the_golden_bag",
              "tests/test_bag_damage.py::test_damaged_bags_give_one_line_errors")

# (id, file, original text (must occur exactly once), mistaken text)
MUTANTS = [
    # --- model: scaling factors -------------------------------------------------------
    ("mf-trail-lfzo", CO, '"TRAIL_LFZO": v["LFZO"] if mf_tyre else 1.0,',
     '"TRAIL_LFZO": 1.0,'),
    ("mf-arm-fz0", CO, '"S_FZ0": v["FNOMIN"] if mf_tyre else fz0p,', '"S_FZ0": fz0p,'),
    ("mf-fz0p", CO, 'fz0p = v["FNOMIN"] * v["LFZO"]', 'fz0p = v["FNOMIN"]'),
    ("mf-arm-ls", MF, "+ (c[SSZ3] + c[SSZ4] * dfz) * gz) * c[LS])",
     "+ (c[SSZ3] + c[SSZ4] * dfz) * gz))"),
    ("mf-lxal", MF, "* c[LXAL]\n", "\n"),
    ("mf-lvyka", MF, "* c[LVYKA] * smooth", "* smooth"),
    ("mf-lvmx", MF, "c[QSX1] * c[LVMX]", "c[QSX1]"),
    ("mf-lres", MF, "* ((c[QDZ6] + c[QDZ7] * dfz) * c[LRES]", "* ((c[QDZ6] + c[QDZ7] * dfz)"),
    ("mf-bt-lmuy", MF, "* (1.0 + c[QBZ4] * gz + c[QBZ5] * abs(gz)) * c[LKY] / lmuy)",
     "* (1.0 + c[QBZ4] * gz + c[QBZ5] * abs(gz)) * c[LKY] * lmuy)"),
    # --- model: pressure ----------------------------------------------------------------
    ("mf-kya-ppy1", MF, "c[PKY1] * c[FZ0P] * (1.0 + c[PPY1] * dpi)",
     "c[PKY1] * c[FZ0P] * (1.0 - c[PPY1] * dpi)"),
    ("mf-kya-ppy2", MF, "* (1.0 + c[PPY2] * dpi)))) * c[LKY]",
     "* (1.0 + c[PPY1] * dpi)))) * c[LKY]"),
    ("mf-my-qsy8", MF, "(press / c[NOMPRES]) ** c[QSY8]", "(press / c[INFLPRES]) ** c[QSY8]"),
    ("mf-my-camber", MF, "(c[QSY5] + c[QSY6] * fzr) * gamma * gamma",
     "(c[QSY5] + c[QSY6] * fzr) * gamma"),
    # --- model: low speed ---------------------------------------------------------------
    ("mf-lowspeed-alpha", MF,
     "alpha = alpha * min((1.0 + abs(t_in)) * ax * c[INV_VXLOW], 1.0)",
     "alpha = alpha * min(ax * c[INV_VXLOW], 1.0)"),
    ("mf-lowspeed-kappa", MF, "kappa = kappa * lin", "kappa = kappa * smooth"),
    ("mf-lowspeed-smooth", MF, "smooth = 0.5 * (1.0 - cos(PI * lin))", "smooth = lin"),
    ("mf-my-ramp-dir", MF, "ramp = clip(v_roll * c[INV_VXLOW], -1.0, 1.0)",
     "ramp = clip(abs(v_roll) * c[INV_VXLOW], -1.0, 1.0)"),
    # --- model: reversing ---------------------------------------------------------------
    ("mf-shx-dirn", MF, "SHx = (c[PHX1] + c[PHX2] * dfz) * c[LHX] * smooth * dirn",
     "SHx = (c[PHX1] + c[PHX2] * dfz) * c[LHX] * smooth"),
    ("mf-svx-dirn", MF, "* c[LVX] * lmux * smooth * dirn", "* c[LVX] * lmux * smooth"),
    ("mf-shy-all-dirn", MF,
     "SHy = ((c[PHY1] + c[PHY2] * dfz) * c[LHY] * dirn + c[PHY3] * gy) * smooth",
     "SHy = ((c[PHY1] + c[PHY2] * dfz) * c[LHY] + c[PHY3] * gy) * smooth * dirn"),
    ("mf6-svy-dirn", MF, "SVy = (svy + SVyg) * smooth  ", "SVy = (svy + SVyg) * smooth * dirn"),
    # --- kinematics -----------------------------------------------------------------------
    ("kin-kappa-vx", KI, "return -vsx / ax, math.atan(vy / ax)",
     "return -vsx / vx, math.atan(vy / ax)"),
    ("kin-alpha-vx", KI, "return -vsx / ax, math.atan(vy / ax)",
     "return -vsx / ax, math.atan(vy / vx)"),
    ("kin-spin-sign", KI, "return -sign * (yaw_rate - (1.0 - eps_gamma) * omega * math.sin(gamma))",
     "return -sign * (yaw_rate + (1.0 - eps_gamma) * omega * math.sin(gamma))"),
    ("kin-yaw-rate", KI, "(wz - omega * sin_g) / (1.0 - sin_g * sin_g),", "wz,"),
    ("kin-heading", KI, "xcx, xcy = ey / nx, -ex / nx", "xcx, xcy = -ey / nx, ex / nx"),
    ("kin-camber-sign", KI, "gamma = math.asin(sin_g)", "gamma = -math.asin(sin_g)"),
    ("kin-arm-y", KI, "dx * xcx + dy * xcy, dx * ycx + dy * ycy, dz)",
     "dx * xcx + dy * xcy, -(dx * ycx + dy * ycy), dz)"),
    ("kin-pen-rate", KI, "unloaded_radius - reach, -vz_w / uz,",
     "unloaded_radius - reach, vz_w / uz,"),
    # --- frames ---------------------------------------------------------------------------
    ("frames-quat-row3", FR, "(xz - wy, yz + wx, 1.0 - xx - yy))",
     "(xz + wy, yz - wx, 1.0 - xx - yy))"),
    ("frames-side", FR, 'if file_side in ("LEFT", "RIGHT") and file_side.lower() != side:',
     'if file_side in ("LEFT", "RIGHT") and file_side.lower() == side:'),
    ("grid-force-rot", GR,
     "force = frames.rotate_t(Rw, frames.rotate(output.rotation, output.force))",
     "force = frames.rotate(Rw, frames.rotate(output.rotation, output.force))"),
    ("grid-moment-contact", GR,
     "moment = frames.rotate_t(Rw, frames.rotate(output.rotation, output.moment_centre))",
     "moment = frames.rotate_t(Rw, frames.rotate(output.rotation, output.moment))"),
    # --- transient ------------------------------------------------------------------------
    ("tr-damp-size", TR, "d_low = 0.5 * g[G_K_VLOW] * (1.0 + cos(math.pi * r))",
     "d_low = g[G_K_VLOW] * (1.0 + cos(math.pi * r))"),
    ("tr-damp-dir-y", TR, "tan_at = _damped(tan_at, d_low * vy / kya if kya > 0 else 0.0)",
     "tan_at = _damped(tan_at, -d_low * vy / kya if kya > 0 else 0.0)"),
    ("tr-damp-dir-x", TR, "kt = _damped(kt, -d_low * vsx / kxk if kxk > 0 else 0.0)",
     "kt = _damped(kt, d_low * vsx / kxk if kxk > 0 else 0.0)"),
    ("tr-nl-rescale", TR, "st[S_V_ALPHA] *= sa / st[S_SIGMA_ALPHA]",
     "st[S_V_ALPHA] *= st[S_SIGMA_ALPHA] / sa"),
    ("tr-nl-ratio", TR, "abs(slope / kya0))) if kya0 else sigma0",
     "abs(kya0 / slope))) if kya0 else sigma0"),
    ("tr-sigma-camber", TR, "sk, sa_g = relaxation.sigmas(c, fz, gamma_c, g[G_FORM]",
     "sk, sa_g = relaxation.sigmas(c, fz, 0.0, g[G_FORM]"),
    ("tr-camber-input", TR, "a1_0, a1_1, a1_2 = -vsx, vy, ax * gamma_c",
     "a1_0, a1_1, a1_2 = -vsx, vy, vx * gamma_c"),
    ("tr-mcz", TR, "out[O_MCZ] = mz + rx * fy - ry * fx", "out[O_MCZ] = mz - rx * fy + ry * fx"),
    ("tr-mcx", TR, "out[O_MCX] = mx + ry * fz - rz * fy", "out[O_MCX] = mx + ry * fz + rz * fy"),
    ("tr-input-ramp", TR, "if st[S_HAS_PREV] and not g[G_ZOH]:", "if st[S_HAS_PREV] and g[G_ZOH]:"),
    ("rx-camber-sign", RX, "* (1.0 - c[PKY3] * abs(gamma * c[LGAY])) * c[UNLOADED_RADIUS]",
     "* (1.0 + c[PKY3] * abs(gamma * c[LGAY])) * c[UNLOADED_RADIUS]"),
    ("rx-pacejka-camber", RX, "return abs(kya(c, fz, gamma * c[LGAY], dpi)) / c_fy",
     "return abs(kya(c, fz, 0.0, dpi)) / c_fy"),
    # --- scheduling -----------------------------------------------------------------------
    ("grid-substep-ceil", GR, "k = -(-stamp // self.substep_ns)", "k = stamp // self.substep_ns"),
    ("grid-select-left", GR, "i = bisect.bisect_right(ch.stamps, t_ns) - 1",
     "i = bisect.bisect_left(ch.stamps, t_ns) - 1"),
    ("grid-n-plus-one", GR, "return self._run((now_ns - self.model_ns) // self.substep_ns)",
     "return self._run((now_ns - self.model_ns) // self.substep_ns + 1)"),
    ("grid-first-align", GR,
     "self.model_ns = max(lower, (-(-first // self.substep_ns) - 1) * self.substep_ns)",
     "self.model_ns = max(lower, first - self.substep_ns)"),
    # --- output frames ---------------------------------------------------------------------
    ("msg-contact-frame", MS, "cdr.OutputEncoder([(self._frame[w], self._contact[w])",
     "cdr.OutputEncoder([(self._frame[w], self._frame[w])"),
    ("msg-wheel-frame", MS, "cdr.OutputEncoder([(self._frame[w], self._contact[w])",
     "cdr.OutputEncoder([(self._contact[w], self._contact[w])"),
    # --- set B: written after the tests of step 3 (held out from them) ---------------------
    ("b-mf-dfz-fnomin", MF, "dfz = (Fz - Fz0p) / Fz0p ", "dfz = (Fz - Fz0p) / c[FNOMIN] "),
    ("b-mf-mz-fzmin", MF, "Fz_mz = (u_fz > 0.0) * max(Fz, c[FZMIN])", "Fz_mz = Fz"),
    ("b-mf-shf", MF, "SHf = SHy + SVy / Kyap", "SHf = SHy"),
    ("b-mf-br-cy", MF, "Br = c[QBZ9] * c[LKY] / lmuy + c[QBZ10] * By * Cy",
     "Br = c[QBZ9] * c[LKY] / lmuy + c[QBZ10] * By"),
    ("b-mf-areq-sign", MF, "ar_eq = atan(sqrt(sq(tan(ar)) + kk)) * sign(ar)",
     "ar_eq = atan(sqrt(sq(tan(ar)) + kk)) * sign(at)"),
    ("b-mf-ex-pex4", MF, "* (1.0 - c[PEX4] * sign(kx)) * c[LEX], 1.0)",
     "* (1.0 + c[PEX4] * sign(kx)) * c[LEX], 1.0)"),
    ("b-mf-mx-lowload", MF, "Mx = c[UNLOADED_RADIUS] * Fz_mx * c[LMX] * mx",
     "Mx = c[UNLOADED_RADIUS] * Fz * c[LMX] * mx"),
    ("b-tr-kt-sigma", TR, "kt = st[S_U] / sk ", "kt = st[S_U] / sa "),
    ("b-tr-bg-sigma", TR, "bk, ba, bg = ax / sk, ax / sa, ax / sa_g",
     "bk, ba, bg = ax / sk, ax / sa, ax / sk"),
    ("b-tr-widen", TR, "widen = 1.0 / (1.0 - r)", "widen = 1.0 - r"),
    ("b-kin-rig-omega", KI, "omega = (vx + kappa * abs(vx)) / re\n    r = re",
     "omega = (vx + kappa * vx) / re\n    r = re"),
    ("b-rx-ptx3-sign", RX, "exp(-c[PTX3] * dfz)", "exp(c[PTX3] * dfz)"),
    ("b-grid-drop-oldest", GR, "del ch.samples[-1], ch.stamps[-1]",
     "del ch.samples[0], ch.stamps[0]"),
    ("b-frames-rotate-t", FR, "R[0][1] * v[0] + R[1][1] * v[1] + R[2][1] * v[2],",
     "R[1][0] * v[0] + R[1][1] * v[1] + R[1][2] * v[2],"),
    # --- set C: written in session 2 before any of its tests (held out from them) ----------
    # batch.advance
    ("c-batch-first-dt", BA, "h = 0.0 if fresh[i] else dt", "h = dt"),
    ("c-batch-fresh-kept", BA, "stepped[i] += 1\n                fresh[i] = False",
     "stepped[i] += 1"),
    ("c-batch-reset-fresh", BA, "resets[i] += 1\n                fresh[i] = True",
     "resets[i] += 1\n                fresh[i] = False"),
    # tire_grid: scheduling and gather
    ("c-grid-gather-first", GR, "inputs[k - 1, i] = sample.row[:N_INPUT]",
     "inputs[k - 1, i] = (last[i] or sample).row[:N_INPUT]"),
    ("c-grid-supersede-floor", GR,
     "if i > 0 and -(-ch.stamps[i - 1] // self.substep_ns) == k:",
     "if i > 0 and ch.stamps[i - 1] // self.substep_ns == k:"),
    ("c-grid-select-index", GR, "return ch.samples[0]", "return ch.samples[i]"),
    ("c-grid-ready-max", GR, "t = min(min(newest), now_ns)", "t = min(max(newest), now_ns)"),
    ("c-grid-stale-future", GR, "i = bisect.bisect_right(ch.stamps, now_ns) - 1",
     "i = len(ch.stamps) - 1"),
    ("c-grid-lockstep-max", GR, "self._floor(min(ch.stamps[-1] for ch",
     "self._floor(max(ch.stamps[-1] for ch"),
    ("c-grid-incl-radians", GR, "math.sin(math.radians(limits.inclination_deg))])",
     "math.radians(limits.inclination_deg)])"),
    ("c-grid-vel-rotate-t", GR, "vw = frames.rotate_c(R, lin)", "vw = frames.rotate_t_c(R, lin)"),
    # messages / node_config input checks
    ("c-msg-lead-abs", MS, "stamp - now_ns > self._max_lead_ns",
     "abs(stamp - now_ns) > self._max_lead_ns"),
    ("c-msg-load-zero", MS, "0.0 <= fz <= limit", "0.0 < fz <= limit"),
    ("c-msg-child-name", MS, "if child != self._frame[wheel]:", "if child != wheel:"),
    ("c-cfg-range-nan", NC, "if not lo <= value <= hi:", "if value < lo or value > hi:"),
    ("c-cfg-hold-swap", NC, 'return "zero_order" if self.mode == "lockstep" else "first_order"',
     'return "first_order" if self.mode == "lockstep" else "zero_order"'),
    ("c-cfg-cfy-copy", NC, "c_fy=cfg.carcass_stiffness_y or None",
     "c_fy=cfg.carcass_stiffness_x or None"),
    # relaxation, vertical
    ("c-rx-no-fzmin", RX, "fz = min(max(fz, c[FZMIN]), c[FZMAX])", "fz = min(fz, c[FZMAX])"),
    ("c-rx-pty2-fnomin", RX, "atan(fz / (c[PTY2] * c[FZ0P]))", "atan(fz / (c[PTY2] * c[FNOMIN]))"),
    ("c-rx-pcfy2-linear", RX, "(1.0 + c[PCFY1] * dfz + c[PCFY2] * dfz * dfz)",
     "(1.0 + c[PCFY1] * dfz + c[PCFY2] * dfz)"),
    ("c-vert-qfz2-linear", VE,
     "* (c[Q_FZ1] * x + c[Q_FZ2] * x * x)\n               * c[FNOMIN], 0.0)",
     "* (c[Q_FZ1] * x + c[Q_FZ2] * x)\n               * c[FNOMIN], 0.0)"),
    ("c-vert-defl-root", VE, "sqrt(max(b * b + 4.0 * a * k, 0.0))",
     "sqrt(max(b * b + 2.0 * a * k, 0.0))"),
    ("c-vert-62-ratio", VE, "ratio = rl / r_om", "ratio = r_om / rl"),
    ("c-vert-61-free-radius", TR,
     "rho = pen + _free_radius(c, inp[I_OMEGA]) - c[UNLOADED_RADIUS]", "rho = pen"),
    # frames
    ("c-frames-quat-row2", FR, "(xy + wz, 1.0 - xx - zz, yz - wx)",
     "(xy - wz, 1.0 - xx - zz, yz - wx)"),
    ("c-frames-quat-nan", FR, "return abs(n2 - 1.0) <= 2.0 * tol",
     "return not abs(n2 - 1.0) > 2.0 * tol"),
    ("c-frames-quat-unnormed", FR, "s = 2.0 / n2", "s = 2.0"),
    ("c-frames-use-mode", FR, "sign = -1 if use_mode_mirrored else 1", "sign = 1"),
    # kinematics.contact_from_wheel
    ("c-kin-omega-world-y", KI, "omega = wx * ex + wy * ey + wz * ez", "omega = wy"),
    ("c-kin-reach-vertical", KI, "reach = (pz - road_height) / uz", "reach = pz - road_height"),
    ("c-kin-yc-handed", KI, "ycx, ycy = -xcy, xcx", "ycx, ycy = xcy, -xcx"),
    # transient step
    ("c-tr-airborne-camber", TR, "st[S_U] = st[S_V_ALPHA] = st[S_V_GAMMA] = st[S_V_PHI] = 0.0",
     "st[S_U] = st[S_V_ALPHA] = 0.0"),
    ("c-tr-mcy", TR, "out[O_MCY] = my + rz * fx - rx * fz", "out[O_MCY] = my - rz * fx + rx * fz"),
    ("c-tr-slide-mu", TR, "st[S_KAPPA_SLIDE] = res[11] * res[5] / res[9]",
     "st[S_KAPPA_SLIDE] = res[12] * res[5] / res[9]"),
    ("c-tr-rz-static", TR,
     "rx, ry, rz = 0.0, 0.0, -(c[UNLOADED_RADIUS] - fz / c[VERTICAL_STIFFNESS])",
     "rx, ry, rz = 0.0, 0.0, -c[UNLOADED_RADIUS]"),
    ("c-tr-re-unloaded", TR, "re = mf.rolling_radius(c, fz, omega, dpi)",
     "re = c[UNLOADED_RADIUS]"),
    ("c-tr-nl-prev-tan", TR, "prev = atan(st[S_V_ALPHA] / st[S_SIGMA_ALPHA])",
     "prev = st[S_V_ALPHA] / st[S_SIGMA_ALPHA]"),
    # magic_formula: combined slip and moments
    ("c-mf-kk-square", MF, "kk = sq(Kxk / Kyap) * kappa * kappa",
     "kk = (Kxk / Kyap) * kappa * kappa"),
    ("c-mf-rby3-sign", MF, "sq(c[RBY2] * (alpha - c[RBY3])))", "sq(c[RBY2] * (alpha + c[RBY3])))"),
    ("c-mf-dvyk-mux", MF, "DVyk = (muy * Fz * (c[RVY1]", "DVyk = (mux * Fz * (c[RVY1]"),
    ("c-mf-gxa0-shift", MF, "Gxa = Gxa / cos(Cxa * shape_atan(b0, Exa))",
     "Gxa = Gxa / cos(Cxa * atan(b0))"),
    ("c-mf-mz-arm-sign", MF, "+ Mzr + s_arm * Fx) * c[ON_Y]", "+ Mzr - s_arm * Fx) * c[ON_Y]"),
    ("c-mf-mx-qsx3-sign", MF, "+ c[QSX3] * Fy / Fz0)", "- c[QSX3] * Fy / Fz0)"),
    ("c-mf-svy0-smooth", MF, "SVy0 = Fz * (c[PVY1] + c[PVY2] * dfz) * c[LVY] * lmuy * smooth",
     "SVy0 = Fz * (c[PVY1] + c[PVY2] * dfz) * c[LVY] * lmuy"),
    ("c-mf-ppz1-sign", MF, "(1.0 - c[PPZ1] * dpi)", "(1.0 + c[PPZ1] * dpi)"),
]


def _set_of(mid: str) -> str:
    """The held-out set a mutant belongs to: A (session 1, first), B, C (session 2)."""
    return {"b-": "B", "c-": "C"}.get(mid[:2], "A")


def _copy_tree(dst: str) -> None:
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard"], cwd=ROOT,
                           capture_output=True, text=True, check=True).stdout.split("\n")
    for f in filter(None, files):
        src = os.path.join(ROOT, f)
        if not os.path.isfile(src):
            continue
        os.makedirs(os.path.dirname(os.path.join(dst, f)), exist_ok=True)
        shutil.copy2(src, os.path.join(dst, f))


def _pytest(tree: str, args: list[str], timeout: float, jit: bool = False
            ) -> tuple[bool, str]:
    env = dict(os.environ, PYTHONPATH=tree, PYTHONDONTWRITEBYTECODE="1")
    if not (JIT or jit):
        env["NUMBA_DISABLE_JIT"] = "1"
    env.setdefault("ROS_DOMAIN_ID", "100")
    env.setdefault("TIRE_TEST_DOMAIN_BASE", env["ROS_DOMAIN_ID"])
    cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider",
           "-o", "addopts=", *args]
    try:
        p = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True,
                           timeout=timeout)
    except subprocess.TimeoutExpired:
        return False, "timeout"
    failed = [ln.split(" ")[1] for ln in p.stdout.splitlines() if ln.startswith("FAILED ")
              or ln.startswith("ERROR ")]
    return p.returncode == 0, (failed[0] if failed else p.stdout.strip().splitlines()[-1:]
                               and p.stdout.strip().splitlines()[-1])


def _warm_up(tree: str, timeout: float) -> None:
    """Compile the tree's tyre step into its cache before nodes start (a cold cache costs a
    compilation inside each node's start-up wait)."""
    env = dict(os.environ, PYTHONPATH=tree, PYTHONDONTWRITEBYTECODE="1")
    env.pop("NUMBA_DISABLE_JIT", None)
    subprocess.run([sys.executable, "-c", "from tire_model import batch; batch.warm_up()"],
                   cwd=tree, env=env, capture_output=True, timeout=timeout)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("-k", default="", help="only mutants whose id contains one of these "
                    "comma-separated strings")
    ap.add_argument("--set", default="", help="only the held-out sets named (letters, e.g. C "
                    "or AB)")
    ap.add_argument("--list", action="store_true")
    ap.add_argument("--with-bag", action="store_true",
                    help="also run the ROS and bag tests for core-model mutants, and count "
                    "the regression records (golden bag, damaged-bag byte layout)")
    ap.add_argument("--timeout", type=float, default=900.0)
    ap.add_argument("--jit", action="store_true",
                    help="run the mutants compiled by numba (default NUMBA_DISABLE_JIT=1: the "
                    "very same source as plain Python, no compile per mutant)")
    ap.add_argument("--no-baseline", action="store_true",
                    help="skip the check that the unmutated fast suite passes in the copy")
    a = ap.parse_args()
    global JIT
    JIT = a.jit
    keys = a.k.split(",")
    chosen = [m for m in MUTANTS if any(k in m[0] for k in keys)
              and (not a.set or _set_of(m[0]) in a.set.upper())]
    if a.list:
        for mid, f, old, new in chosen:
            n_old = open(os.path.join(ROOT, f), encoding="utf-8").read().count(old)
            mark = "" if n_old == 1 else f"  [n/a: text found {n_old} times]"
            print(f"{mid:22s} {f}: {old.strip()!r} -> {new.strip()!r}{mark}")
        return 0
    base = tempfile.mkdtemp(prefix="tire_mutants_")
    if os.path.isdir(SHARED):
        os.symlink(SHARED, os.path.join(base, "shared"))   # the tests read ../shared
    tree = os.path.join(base, "tree")
    _copy_tree(tree)
    rest = sorted(os.path.relpath(f, tree) for f in glob.glob(os.path.join(tree, "tests",
                                                                           "test_*.py")))
    ros_tests = [f for f in _ros_tests(tree) if f not in NEVER]
    rest = [f for f in rest if f not in ros_tests and f not in NEVER]
    order = [f for f in FIRST if f in rest] + [f for f in rest if f not in FIRST]
    skip = NOT_RUN + (() if a.with_bag else REGRESSION)
    fast = [*order, *(f"--deselect={t}" for t in SLOW + skip)]
    ros_args = [*ros_tests, *(f"--deselect={t}" for t in skip)]
    if not a.no_baseline:
        ok, why = _pytest(tree, fast, a.timeout)
        if not ok:
            print(f"the unmutated fast suite fails in the copy ({why}): fix that first")
            shutil.rmtree(base, ignore_errors=True)
            return 2
    caught = missed = na = 0
    per_set: dict[str, list[int]] = {}      # set name -> [caught, missed]
    not_applied: list[str] = []
    ros_base = None      # (ok, why) of the unmutated ROS tests, run when first needed
    t0 = time.time()
    for mid, rel, old, new in chosen:
        path = os.path.join(tree, rel)
        text = open(path, encoding="utf-8").read()
        if text.count(old) != 1:
            print(f"n/a     {mid:22s} (text found {text.count(old)} times: code changed)",
                  flush=True)
            na += 1
            not_applied.append(mid)
            continue
        stamp = os.stat(path).st_mtime_ns
        open(path, "w", encoding="utf-8").write(text.replace(old, new))
        # numba's cache keys a source by (mtime, size): give the mutant its own mtime (two
        # writes within a clock tick would share one and load the stale compiled original)
        # and the restored file its original one (its cached compile is valid again)
        os.utime(path, ns=(stamp + 7_000_000_000, stamp + 7_000_000_000))
        try:
            ok, why = _pytest(tree, fast, a.timeout)
            stage = "fast"
            if ok:
                ok, why = _pytest(tree, list(SLOW), a.timeout)
                stage = "slow"
            if ok and (rel in ROS_AFFECTED or a.with_bag):
                # compiled (a node in plain Python at a 1 kHz substep falls behind, and a
                # timing failure would count as a catch); the unmutated ROS tests must
                # pass first, once, the same way
                if ros_base is None:
                    open(path, "w", encoding="utf-8").write(text)
                    os.utime(path, ns=(stamp, stamp))
                    _warm_up(tree, a.timeout)
                    ros_base = _pytest(tree, ros_args, a.timeout, jit=True)
                    print(f"(ROS tests unmutated, compiled: "
                          f"{'pass' if ros_base[0] else 'FAIL ' + ros_base[1]})", flush=True)
                    open(path, "w", encoding="utf-8").write(text.replace(old, new))
                    os.utime(path, ns=(stamp + 7_000_000_000, stamp + 7_000_000_000))
                if not ros_base[0]:
                    open(path, "w", encoding="utf-8").write(text)
                    shutil.rmtree(base, ignore_errors=True)
                    raise SystemExit("the unmutated ROS tests fail in the copy: fix that first")
                _warm_up(tree, a.timeout)
                ok, why = _pytest(tree, ros_args, a.timeout, jit=True)
                stage = "ros"
        finally:
            open(path, "w", encoding="utf-8").write(text)
            os.utime(path, ns=(stamp, stamp))
        tally = per_set.setdefault(_set_of(mid), [0, 0])
        if ok:
            missed += 1
            tally[1] += 1
            print(f"MISSED  {mid:22s} {rel}", flush=True)
        else:
            caught += 1
            tally[0] += 1
            print(f"caught  {mid:22s} by {why} ({stage})", flush=True)
    shutil.rmtree(base, ignore_errors=True)
    n = caught + missed
    print(f"\n{caught}/{n} mutants caught ({100.0 * caught / max(n, 1):.1f} %), {na} not "
          f"applicable, {time.time() - t0:.0f} s")
    for name, (c_, m_) in sorted(per_set.items()):
        print(f"  set {name}: {c_}/{c_ + m_} caught ({100.0 * c_ / max(c_ + m_, 1):.1f} %)")
    if not_applied:
        print(f"NOT APPLIED (retarget them): {', '.join(not_applied)}")
    return 0 if n and caught / n >= 0.95 and not not_applied else 1


if __name__ == "__main__":
    sys.exit(main())
