"""The bundled paper tables (issue 6): they load with the values of the source CSVs.

Every expected number below was copied by hand from the project's transcription of the paper's
tables (Aiello, Sikandar et al. 2021, SI Tables S4-S6), not from the bundled files; the comment by
each names the table and the row. The tests check the package's loaders against those copies.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import mothbem as mb
from mothbem.reference import tables

CODES = ("AF", "AI", "AL", "AP", "EA", "EI", "HE", "HL", "PM", "SO")
ROW = {v: i for i, v in enumerate(mb.VARIABLES)}  # chi, beta, phi, theta, alpha, u, w
COL = {c: i for i, c in enumerate(("a0", "a1", "a2", "a3", "b1", "b2", "b3"))}


def brute_pp(coeffs: np.ndarray, n_grid: int = 200_000) -> float:
    """max - min of a third-order Fourier series over one period, on a fine grid of phases."""
    s = np.arange(n_grid) / n_grid
    x = np.full(n_grid, coeffs[0])
    for k in (1, 2, 3):
        x += coeffs[k] * np.cos(2 * np.pi * k * s) + coeffs[3 + k] * np.sin(2 * np.pi * k * s)
    return float(x.max() - x.min())


# -- species list ---------------------------------------------------------------------------------


def test_species_list():
    sp = mb.species()
    assert tuple(sp) == CODES
    # species.csv, rows "HL,Hyles lineata,Sphingidae,hawkmoth" and
    # "AL,Actias luna,Saturniidae,silkmoth"
    assert sp["HL"]["species"] == "Hyles lineata"
    assert sp["HL"]["family"] == "Sphingidae"
    assert sp["AL"]["species"] == "Actias luna"
    assert sp["AL"]["family"] == "Saturniidae"
    # species.csv, row "SO,Smerinthus ophthalmica,Sphingidae,hawkmoth"
    assert sp["SO"]["species"] == "Smerinthus ophthalmica"
    assert sum(r["family"] == "Sphingidae" for r in sp.values()) == 5


# -- Table S6 -------------------------------------------------------------------------------------

# (code, variable, coefficient, value in rad or m/s), from table_s6_fourier_pretrim.csv:
S6_CELLS = [
    ("HL", "phi", "a1", 0.9513),  # row "phi,rad,a1", column HL
    ("AL", "alpha", "b1", -0.2561),  # row "alpha,rad,b1", column AL
    ("AF", "chi", "a0", 0.4252),  # row "chi,rad,a0", column AF
    ("EI", "theta", "a3", -0.0579),  # row "theta,rad,a3" (printed a4 in the OCR), column EI
    ("AP", "beta", "b3", 0.0523),  # row "beta,rad,b3", column AP
    ("AL", "u", "a0", 2.9599),  # row "u,m/s,a0", column AL
    ("PM", "w", "b3", -0.0028),  # row "w,m/s,b3", column PM
    ("SO", "alpha", "b2", -0.0427),  # row "alpha,rad,b2", column SO
    ("HE", "phi", "b1", 0.3849),  # row "phi,rad,b1", column HE
    ("EA", "phi", "b3", 0.0),  # row "phi,rad,b3", column EA (printed -0.0000)
]


@pytest.mark.parametrize("code, var, coef, value", S6_CELLS)
def test_table_s6_cells(code, var, coef, value):
    t = mb.reference.table_s6(code)
    assert t.shape == (7, 7)
    assert t[ROW[var], COL[coef]] == value


def test_table_s6_rows_of_one_species():
    # table_s6_fourier_pretrim.csv, column HL, rows "phi,rad,a0" .. "phi,rad,b3"
    np.testing.assert_array_equal(
        mb.reference.table_s6("HL")[ROW["phi"]],
        [0.3855, 0.9513, -0.0026, 0.0072, 0.0098, -0.0665, -0.0035],
    )
    # column AF, rows "u,m/s,a0" .. "u,m/s,b3"
    np.testing.assert_array_equal(
        mb.reference.table_s6("AF")[ROW["u"]],
        [2.0172, -0.0249, -0.0143, -0.0017, -0.0715, 0.0073, 0.0074],
    )


def test_table_s6_is_read_only():
    t = mb.reference.table_s6("HL")
    with pytest.raises(ValueError):
        t[0, 0] = 1.0
    assert (
        mb.reference.table_s6("HL")[ROW["chi"], COL["a0"]] == 0.5591
    )  # row "chi,rad,a0", column HL


# -- Table S4 -------------------------------------------------------------------------------------

# (code, quantity, value as printed), from table_s4_trim_recorded_speed.csv:
S4_CELLS = [
    ("AF", "k_D", 2.000),  # row "k_D,1"
    ("SO", "theta_pp", 6.631),  # row "theta_pp,deg"
    ("HL", "n", 38.968),  # row "n,Hz"
    ("AL", "My_over_mgr2", 0.278),  # row "My_over_mgr2,1" (Actias luna did not trim)
    ("EI", "beta_r", 0.662),  # row "beta_r,deg"
    ("AP", "phi_pp", 122.319),  # row "phi_pp,deg"
    ("AI", "Fz_over_mg", -1.002),  # row "Fz_over_mg,1"
    ("PM", "alpha_mean", 77.788),  # row "alpha_mean,deg"
    ("HE", "theta_mean", -0.461),  # row "theta_mean,deg"
    ("EA", "k_L", 0.766),  # row "k_L,1"
    ("AF", "chi_pp", 2.165),  # row "chi_pp,deg"
    ("SO", "Fx_over_mg", 0.000),  # row "Fx_over_mg,1"
]


@pytest.mark.parametrize("code, quantity, value", S4_CELLS)
def test_table_s4_cells(code, quantity, value):
    assert mb.table_s4(code)[quantity] == value


def test_table_s4_si_converts_angles_only():
    deg = mb.table_s4("HL")
    si = mb.table_s4("HL", si=True)
    assert si["n"] == 38.968  # row "n,Hz": stays in Hz
    assert si["k_L"] == 0.843 and si["k_D"] == 1.696  # rows "k_L,1", "k_D,1"
    assert si["Fx_over_mg"] == -0.001  # row "Fx_over_mg,1"
    assert si["phi_pp"] == pytest.approx(118.344 * math.pi / 180, rel=1e-15)  # "phi_pp,deg"
    assert si["beta_r"] == pytest.approx(-0.227 * math.pi / 180, rel=1e-15)  # "beta_r,deg"
    assert deg["phi_pp"] == 118.344  # unchanged by the si call
    assert set(si) == set(deg)


# -- Table S5 -------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "code, value",
    [
        ("HL", 29.26),  # table_s5_inertial_power.csv, row "mean_abs_inertial_power...", column HL
        ("AF", 55.7),  # same row, column AF
        ("AL", 11.0),  # same row, column AL
        ("SO", 29.9),  # same row, column SO
    ],
)
def test_table_s5_cells(code, value):
    assert mb.table_s5(code) == value


# -- unknown codes --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "fn",
    [
        mb.table_s4,
        mb.table_s5,
        mb.reference.table_s6,
        mb.table_s6_kinematics,
        mb.reference.table_s4_kinematics,
    ],
)
def test_unknown_code(fn):
    with pytest.raises(ValueError, match="unknown species code 'XX'"):
        fn("XX")


# -- kinematics objects ---------------------------------------------------------------------------


def test_table_s6_kinematics():
    kin = mb.table_s6_kinematics("HL")
    np.testing.assert_array_equal(kin.as_array(), mb.reference.table_s6("HL"))
    # Table S6 has no n or beta_r: Table S4's are used (table_s4..., rows "n,Hz", "beta_r,deg")
    assert kin.n == 38.968
    assert kin.beta_r == pytest.approx(math.radians(-0.227), rel=1e-15)
    other = mb.table_s6_kinematics("HL", n=40.0, beta_r=0.01)
    assert other.n == 40.0 and other.beta_r == 0.01
    np.testing.assert_array_equal(other.as_array(), mb.reference.table_s6("HL"))


# Table S4 by hand, from table_s4_trim_recorded_speed.csv (rows n, beta_r, and each angle's mean
# and p-p, in deg as printed), for three species:
S4_KIN = {
    "HL": dict(
        n=38.968,
        beta_r=-0.227,
        chi=(35.444, 4.156),
        beta=(13.807, 4.083),
        phi=(20.533, 118.344),
        alpha=(81.581, 67.961),
        theta=(0.339, 18.113),
    ),
    "AF": dict(
        n=66.999,
        beta_r=-3.459,
        chi=(34.992, 2.165),
        beta=(12.000, 2.399),
        phi=(25.984, 113.948),
        alpha=(67.967, 53.019),
        theta=(1.000, 4.001),
    ),
    "AL": dict(
        n=13.289,
        beta_r=-0.459,
        chi=(26.649, 23.135),
        beta=(66.000, 22.583),
        phi=(14.559, 132.126),
        alpha=(84.319, 43.913),
        theta=(0.891, 22.662),
    ),
}


@pytest.mark.parametrize("code", sorted(S4_KIN))
def test_table_s4_kinematics(code):
    ref = S4_KIN[code]
    kin = mb.reference.table_s4_kinematics(code)
    assert kin.n == ref["n"]
    assert kin.beta_r == pytest.approx(ref["beta_r"] * math.pi / 180, rel=1e-14, abs=1e-16)
    s6 = mb.reference.table_s6(code)
    for v in ("chi", "beta", "phi", "alpha", "theta"):
        mean_deg, pp_deg = ref[v]
        row = kin.coeffs[v]
        assert row[0] == pytest.approx(mean_deg * math.pi / 180, rel=1e-13, abs=1e-16)
        # p-p by brute force, independent of mothbem's own peak finder
        assert brute_pp(row) == pytest.approx(pp_deg * math.pi / 180, rel=1e-8)
        assert kin.pp(v) == pytest.approx(pp_deg * math.pi / 180, rel=1e-10)
        # the waveform's shape is Table S6's, rescaled: (x - a0) / pp is unchanged
        src = s6[ROW[v]]
        np.testing.assert_allclose(
            row[1:] / brute_pp(row), src[1:] / brute_pp(src), rtol=1e-6, atol=1e-12
        )
    for v in ("u", "w"):  # the flight condition stays recorded
        np.testing.assert_array_equal(kin.coeffs[v], s6[ROW[v]])


@pytest.mark.parametrize("code", CODES)
def test_table_s4_kinematics_all_species(code):
    """Every species: n, beta_r, means and p-p of the trimmed kinematics are Table S4's."""
    s4 = mb.table_s4(code)
    kin = mb.reference.table_s4_kinematics(code)
    assert kin.n == s4["n"]
    assert math.degrees(kin.beta_r) == pytest.approx(s4["beta_r"], abs=1e-12)
    for v in ("chi", "beta", "phi", "alpha", "theta"):
        assert math.degrees(kin.mean(v)) == pytest.approx(s4[f"{v}_mean"], abs=1e-12)
        assert math.degrees(brute_pp(kin.coeffs[v])) == pytest.approx(s4[f"{v}_pp"], abs=1e-6)


# Table S4's chi_pp and beta_pp, deg, copied from table_s4_trim_recorded_speed.csv rows
# "chi_pp,deg" and "beta_pp,deg", in the column order AF AI AL AP EA EI HE HL PM SO:
S4_CHI_PP = (2.165, 6.203, 23.135, 37.706, 2.310, 7.451, 20.121, 4.156, 11.547, 4.555)
S4_BETA_PP = (2.399, 5.577, 22.583, 40.289, 2.495, 7.788, 18.093, 4.083, 11.295, 3.987)


@pytest.mark.parametrize("code, chi_pp, beta_pp", list(zip(CODES, S4_CHI_PP, S4_BETA_PP)))
def test_s4_chi_and_beta_pp_are_the_s6_series_pp(code, chi_pp, beta_pp):
    """docs/model.md section 9: the trim leaves chi_pp and beta_pp at Table S6's (to 0.01 deg)."""
    assert mb.table_s4(code)["chi_pp"] == chi_pp
    assert mb.table_s4(code)["beta_pp"] == beta_pp
    s6 = mb.reference.table_s6(code)
    assert abs(math.degrees(brute_pp(s6[ROW["chi"]])) - chi_pp) < 0.01
    assert abs(math.degrees(brute_pp(s6[ROW["beta"]])) - beta_pp) < 0.01


def test_package_data_readme_states_no_morphology():
    from importlib import resources

    text = " ".join(
        resources.files("mothbem.reference").joinpath("data", "README.md").read_text().split()
    )
    assert "not bundled" in text and "S2" in text
    assert tables.COEFF_ORDER == ("a0", "a1", "a2", "a3", "b1", "b2", "b3")
