"""Young's modulus calibration from bending tests (paper Section 4.1, Eq. 17–23).

Finite differences appear here only as checks of exact derivatives
(J_m = ∂p_m/∂E, ∂G/∂E) and of the sensitivity W = dE/dp_mes.
"""

import argparse
import math
from importlib.resources import files
from pathlib import Path

import numpy as np
import pytest

from cpr_sim.calibration import (CSV_COLUMNS, BendingTest, CalibrationError, calibrate_youngs_modulus,
                                        load_bending_tests, predict_tip_positions)

E_TRUE = 36.1e9
D = 0.002
RHO = 1900.0
EI = E_TRUE * math.pi * D ** 4 / 64.0
SHIPPED = Path(str(files("cpr_sim.data") / "calibration" / "bending_tests_synthetic.csv"))
GENERATOR = Path(__file__).resolve().parents[1] / "scripts" / "make_synthetic_bending_tests.py"
MATERIAL = dict(diameter_m=D, density_kg_per_m3=RHO)


def _loads():
    """A small set like the shipped one: 3 lengths, α = P L²/EI from 0.5 to 5, one inclined load."""
    cases = []
    for L in (0.2, 0.35, 0.5):
        for a in (0.5, 2.0, 5.0):
            P = a * EI / L ** 2
            cases.append(BendingTest(L, (0.0, -P), (L, 0.0)))
    cases.append(BendingTest(0.3, (0.3, -0.5), (0.3, 0.0)))
    return cases


def _with_positions(cases, positions):
    return [BendingTest(c.rod_length_m, c.tip_force_n, tuple(p)) for c, p in zip(cases, positions)]


@pytest.fixture(scope="module")
def exact_cases():
    cases = _loads()
    return _with_positions(cases, predict_tip_positions(cases, E_TRUE, **MATERIAL))


@pytest.fixture(scope="module")
def shipped():
    cases = load_bending_tests(SHIPPED)
    return cases, calibrate_youngs_modulus(cases, **MATERIAL, sigma_x_m=0.5e-3)


# ----------------------------------------------------------------------------- recovery
@pytest.mark.parametrize("e0", [None, 10e9, 120e9], ids=["auto", "low-start", "high-start"])
def test_noise_free_recovery(exact_cases, e0):
    res = calibrate_youngs_modulus(exact_cases, **MATERIAL, e0=e0, sigma_x_m=2e-3)
    assert res.success, res.message
    assert abs(res.youngs_modulus_pa / E_TRUE - 1.0) < 1e-8
    assert res.residual_rms_m < 1e-9
    # zero residuals: ∂G/∂E is its Gauss–Newton part and W = J / Σ‖J‖²
    assert res.dG_dE == pytest.approx(res.dG_dE_gauss_newton, rel=1e-9)
    J = res.jacobian_m_per_pa.reshape(-1)
    assert np.allclose(res.W[0], J / (J @ J), rtol=1e-8)
    assert res.sigma_e_pa == pytest.approx(res.w_pa_per_m * 2e-3)
    assert res.W.shape == (1, 2 * len(exact_cases))


def test_newton_converges_quadratically(exact_cases):
    res = calibrate_youngs_modulus(exact_cases, **MATERIAL, e0=0.8 * E_TRUE)
    err = [abs(e / E_TRUE - 1.0) for e in res.history]
    # last errors before round-off: e_{k+1} ≲ C e_k² with a modest C
    k = max(i for i in range(1, len(err)) if err[i] > 1e-12)
    assert err[k] < 10.0 * err[k - 1] ** 2 + 1e-14, err


def test_self_weight_switch(exact_cases):
    # data generated with self weight, fitted without: E must come out biased (lower: less load, same sag)
    res = calibrate_youngs_modulus(exact_cases, **MATERIAL, include_self_weight=False)
    assert res.success
    assert res.youngs_modulus_pa < E_TRUE * (1 - 1e-3)
    assert res.residual_rms_m > 1e-5


def test_shipped_noisy_data_within_three_sigma(shipped):
    cases, res = shipped
    assert len(cases) >= 18
    assert res.success, res.message
    sigma_e = res.sigma_e_pa
    assert sigma_e == pytest.approx(res.w_pa_per_m * 0.5e-3)
    assert abs(res.youngs_modulus_pa - E_TRUE) < 3.0 * sigma_e
    # residuals consistent with the σ = 0.5 mm noise of the generator
    assert 0.35e-3 < res.residual_rms_m < 0.7e-3
    # the data reach large deflection: some tip has dropped by more than half the rod length
    drop = [-c.tip_position_m[1] / c.rod_length_m for c in cases]
    assert max(drop) > 0.6


def test_shipped_file_matches_its_generator():
    """make_synthetic.py regenerates the shipped CSV byte for byte (fixed seed)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("make_synthetic", GENERATOR)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    cases = mod.load_cases()
    shipped = load_bending_tests(SHIPPED)
    assert len(cases) == len(shipped)
    for a, b in zip(cases, shipped):
        assert a.rod_length_m == pytest.approx(b.rod_length_m, abs=1e-12)
        assert np.allclose(a.tip_force_n, b.tip_force_n, atol=1e-9)
    p = predict_tip_positions(cases, mod.YOUNGS_MODULUS_PA, diameter_m=mod.DIAMETER_M,
                              density_kg_per_m3=mod.DENSITY_KG_PER_M3, modes=mod.GENERATION_MODES)
    noise = np.random.default_rng(mod.SEED).normal(0.0, mod.NOISE_SIGMA_M, size=p.shape)
    assert np.allclose(np.array([c.tip_position_m for c in shipped]), p + noise, atol=0.6e-6)


def test_sigma_e_monte_carlo(exact_cases):
    """σ_E = w σ_x against the spread of E over 30 noise draws.

    With 30 draws the sample standard deviation has a relative standard error
    of 1/√58 ≈ 13 %; the tolerance is ±40 % (≈ 3 standard errors).  The seed
    is fixed, so the test is deterministic (measured ratio is printed).
    """
    sigma_x = 0.5e-3
    base = calibrate_youngs_modulus(exact_cases, **MATERIAL, sigma_x_m=sigma_x)
    rng = np.random.default_rng(7)
    p0 = np.array([c.tip_position_m for c in exact_cases])
    es = []
    for _ in range(30):
        noisy = _with_positions(exact_cases, p0 + rng.normal(0.0, sigma_x, size=p0.shape))
        r = calibrate_youngs_modulus(noisy, **MATERIAL, e0=E_TRUE)
        assert r.success
        es.append(r.youngs_modulus_pa)
    ratio = float(np.std(es, ddof=1)) / base.sigma_e_pa
    print(f"Monte-Carlo std(E) / (w sigma_x) = {ratio:.3f}")
    assert 0.6 < ratio < 1.4
    assert abs(np.mean(es) - E_TRUE) < 3.0 * base.sigma_e_pa / math.sqrt(30)


# ----------------------------------------------------------------------------- derivatives
def test_model_jacobian_against_central_differences(exact_cases):
    P, J = predict_tip_positions(exact_cases, E_TRUE, **MATERIAL, with_jacobian=True)
    h = 1e-4 * E_TRUE
    Pp = predict_tip_positions(exact_cases, E_TRUE + h, **MATERIAL)
    Pm = predict_tip_positions(exact_cases, E_TRUE - h, **MATERIAL)
    fd = (Pp - Pm) / (2 * h)
    assert np.all(np.abs(J) > 0)
    assert np.allclose(J, fd, rtol=1e-6, atol=1e-8 * np.max(np.abs(J)))
    # stiffer rod, smaller sag: the tip rises
    assert np.all(J[:, 1] > 0)


def test_dG_dE_against_central_differences(shipped):
    """∂G/∂E (Eq. 20, incl. the residual × ∂J_m/∂E term) vs a central difference of G(E)."""
    cases, res = shipped
    pe = res.measured_tip_positions_m

    def G(E):
        P, J = predict_tip_positions(cases, E, **MATERIAL, with_jacobian=True)
        return 2.0 * float(np.sum((P - pe) * J))

    E = res.youngs_modulus_pa
    h = 1e-4 * E
    fd = (G(E + h) - G(E - h)) / (2 * h)
    assert G(E) == pytest.approx(0.0, abs=1e-10 * abs(fd) * E)
    second_order = res.dG_dE - res.dG_dE_gauss_newton
    assert abs(second_order) > 1e-5 * res.dG_dE  # the residual term is not negligible at this accuracy
    assert res.dG_dE == pytest.approx(fd, rel=1e-6)
    assert abs(res.dG_dE - fd) < 1e-2 * abs(second_order)


@pytest.mark.parametrize("k", [0, 9, 37])
def test_W_against_perturbed_measurement(shipped, k):
    """W_k = dE/dp_mes,k: recalibrate with coordinate k moved by ±δ (central difference)."""
    cases, res = shipped
    j, c = divmod(k, 2)
    delta = 1e-4

    def calibrated(sign):
        moved = list(cases)
        p = list(cases[j].tip_position_m)
        p[c] += sign * delta
        moved[j] = BendingTest(cases[j].rod_length_m, cases[j].tip_force_n, tuple(p))
        r = calibrate_youngs_modulus(moved, **MATERIAL, e0=res.youngs_modulus_pa)
        assert r.success
        return r.youngs_modulus_pa

    fd = (calibrated(+1) - calibrated(-1)) / (2 * delta)
    W = res.W[0, k]
    gauss_newton = W * res.dG_dE / res.dG_dE_gauss_newton
    assert W == pytest.approx(fd, rel=1e-5)
    # the full ∂G/∂E matters: the Gauss–Newton W would be measurably off
    assert abs(gauss_newton - fd) > 10 * abs(W - fd)


# ----------------------------------------------------------------------------- bad input
HEADER = ",".join(CSV_COLUMNS)


def _write(tmp_path, text, name="tests.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_load_roundtrip_comments_extra_columns(tmp_path):
    p = _write(tmp_path, "# bench 3\n"
               "tip_y_m,rod_length_m,note,tip_force_x_n,tip_force_y_n,tip_x_m\n"
               "-0.0878,0.3,first,0.0,-0.2943,0.2844\n\n# second rod\n-0.1,0.4,,0.1,-0.2,0.38\n")
    cases = load_bending_tests(p)
    assert len(cases) == 2
    assert cases[0].rod_length_m == 0.3
    assert cases[0].tip_force_n == (0.0, -0.2943)
    assert cases[0].tip_position_m == (0.2844, -0.0878)
    assert cases[1].source.endswith("line 6")  # file line numbers, comments and blanks counted


@pytest.mark.parametrize("text, match", [
    ("rod_length_m,tip_force_x_n,tip_force_y_n,tip_x_m\n0.3,0,-0.1,0.29\n", r"line 1: missing column\(s\) tip_y_m"),
    (f"{HEADER}\n0.3,0,-0.1,0.29,-0.05\n0.3,0,nan,0.29,-0.05\n", r"line 3, column tip_force_y_n: .*finite"),
    (f"{HEADER}\n0.3,0,-0.1,inf,-0.05\n", r"line 2, column tip_x_m: .*finite"),
    (f"{HEADER}\n0.0,0,-0.1,0.29,-0.05\n", r"line 2, column rod_length_m: .*positive"),
    (f"{HEADER}\n-0.2,0,-0.1,0.29,-0.05\n", r"line 2, column rod_length_m: .*positive"),
    (f"{HEADER}\n0.3,0,abc,0.29,-0.05\n", r"line 2, column tip_force_y_n: 'abc' is not a number"),
    (f"{HEADER}\n0.3,0,-0.1,0.29\n", r"line 2, column tip_y_m: value missing"),
    (f"# only a header\n{HEADER}\n", r"no data rows"),
    ("", r"empty file"),
])
def test_bad_csv(tmp_path, text, match):
    p = _write(tmp_path, text)
    with pytest.raises(CalibrationError, match=match) as info:
        load_bending_tests(p)
    assert str(p) in str(info.value)


def test_missing_file(tmp_path):
    with pytest.raises(CalibrationError, match="not found"):
        load_bending_tests(tmp_path / "nope.csv")


def test_non_converging_case_is_named(tmp_path):
    # a dead compressive load of 30 EI/L² (≈ 12× the Euler load): no stable equilibrium near the start
    P = 30 * EI / 0.3 ** 2
    p = _write(tmp_path, f"{HEADER}\n0.3,0,-0.3,0.2,-0.2\n0.3,{-P},-0.01,0.29,-0.01\n")
    with pytest.raises(CalibrationError, match=r"tests\.csv line 3: the rod model finds no stable equilibrium"):
        calibrate_youngs_modulus(load_bending_tests(p), **MATERIAL)


def test_bad_arguments(exact_cases):
    with pytest.raises(CalibrationError, match="at least one"):
        calibrate_youngs_modulus([], **MATERIAL)
    with pytest.raises(CalibrationError, match="diameter_m"):
        calibrate_youngs_modulus(exact_cases, diameter_m=0.0, density_kg_per_m3=RHO)
    with pytest.raises(CalibrationError, match="e0"):
        calibrate_youngs_modulus(exact_cases, **MATERIAL, e0=-1.0)
    with pytest.raises(CalibrationError, match="sigma_x_m"):
        calibrate_youngs_modulus(exact_cases, **MATERIAL, sigma_x_m=float("nan"))
    with pytest.raises(CalibrationError, match="no information on E"):
        calibrate_youngs_modulus([BendingTest(0.3, (0.0, 0.0), (0.3, 0.0))], **MATERIAL,
                                 include_self_weight=False, e0=30e9)
    with pytest.raises(CalibrationError, match="sign convention"):  # weights hung but the tip "rose"
        calibrate_youngs_modulus([BendingTest(0.3, (0.0, -0.2), (0.29, 0.05))], **MATERIAL)


# ----------------------------------------------------------------------------- CLI
def _cli(argv):
    from cpr_sim.cli.calibrate_cmds import register

    parser = argparse.ArgumentParser(prog="cpr-sim")
    register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(argv)
    return args.func(args)


def test_cli_prints_e_w_sigma(shipped, capsys):
    _, res = shipped
    assert _cli(["calibrate", str(SHIPPED)]) == 0
    out = capsys.readouterr().out
    assert f"E        = {res.youngs_modulus_pa / 1e9:.4f} GPa" in out
    assert f"w        = {res.w_gpa_per_mm:.4e} GPa/mm" in out
    assert f"({res.w_pa_per_m:.6e} Pa/m)" in out
    assert f"sigma_E  = {2e-3 * res.w_pa_per_m / 1e9:.4f} GPa" in out  # default σ_x = 2 mm
    assert "for sigma_x = 2 mm" in out


def test_cli_options(shipped, capsys):
    _, res = shipped
    assert _cli(["calibrate", str(SHIPPED), "--sigma-x-mm", "0.5", "--diameter-m", "0.002", "--cases"]) == 0
    out = capsys.readouterr().out
    assert f"sigma_E  = {res.sigma_e_pa / 1e9:.4f} GPa" in out
    assert out.count("\n") > 20  # per-case table
    assert _cli(["calibrate", str(SHIPPED), "--no-self-weight", "--diameter-m", "0.0021"]) == 0
    out = capsys.readouterr().out
    assert "without self weight" in out and "d = 2.1 mm" in out


def test_cli_main_bad_file_is_one_line_error(tmp_path, capsys):
    """Through ``cpr_sim.cli.main``: exit 2 and one stderr line naming the file."""
    from cpr_sim import cli

    p = _write(tmp_path, "rod_length_m,tip_x_m\n0.3,0.2\n")
    assert cli.main(["calibrate", str(p)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "missing column" in err and str(p) in err
    assert cli.main(["calibrate", str(SHIPPED), "--sigma-x-mm", "1"]) == 0
    out = capsys.readouterr().out
    assert "GPa/mm" in out and "for sigma_x = 1 mm" in out
