"""Models from other FE codes: the model file, every matrix format, the coefficient expressions,
and each bad input refused naming the term and the file."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.io as sio
import scipy.sparse as sp

from brakefe.fom.foreign import Coefficient, ForeignModelError, load_foreign_model

N = 6


def _matrices() -> dict[str, np.ndarray]:
    """A small squeal model: SPD mass and stiffness, a skew-symmetric gyroscopic damping, a
    symmetric damping and a non-symmetric friction stiffness."""
    r = np.random.default_rng(3)
    a = r.standard_normal((N, N))
    g = r.standard_normal((N, N))
    return {"M": np.eye(N) + 0.1 * (a @ a.T) / N, "K1": 1e6 * (np.eye(N) + a @ a.T / N), "D1": 0.5 * np.eye(N),
            "DG": g - g.T, "KF": 1e5 * r.standard_normal((N, N))}


def _abaqus(path, a: np.ndarray, lower: bool) -> None:
    """Abaqus' matrix output: node = dof // 3 + 1, its DOF = dof % 3 + 1; a symmetric matrix as
    its lower triangle."""
    lines = [f"{i // 3 + 1}, {i % 3 + 1}, {j // 3 + 1}, {j % 3 + 1}, {float(a[i, j])!r}"
             for i in range(N) for j in range(N) if a[i, j] != 0 and (not lower or i >= j)]
    path.write_text("\n".join(lines) + "\n")


def _write(tmp_path, kind: str) -> dict[str, str]:
    """The matrices in one format; the model file's term for each."""
    m = _matrices()
    files = {}
    for name, a in m.items():
        if kind == "mtx":
            sio.mmwrite(str(tmp_path / f"{name}.mtx"), sp.coo_matrix(a), precision=17)
            files[name] = f'"{name}.mtx"'
        elif kind == "npz":
            if name in ("M", "K1"):
                sp.save_npz(tmp_path / f"{name}.npz", sp.csr_matrix(a))
            else:
                np.savez(tmp_path / f"{name}.npz", a)
            files[name] = f'"{name}.npz"'
        elif kind == "hb":
            sio.hb_write(str(tmp_path / f"{name}.rb"), sp.csc_matrix(a))
            files[name] = f'"{name}.rb"'
        elif kind == "abaqus":
            _abaqus(tmp_path / f"{name}.mtx", a, lower=name in ("M", "K1", "D1"))
            files[name] = f'"{name}.mtx"'
    if kind == "mat":
        sio.savemat(str(tmp_path / "all.mat"), m)
        files = {name: f'{{ file = "all.mat", variable = "{name}" }}' for name in m}
    return files


def _model_text(files: dict[str, str]) -> str:
    def term(name, coefficient=None):
        spec = files[name]
        if coefficient is None:
            return spec
        if spec.startswith("{"):
            return spec[:-1] + f', coefficient = "{coefficient}" }}'
        return f'{{ file = {spec}, coefficient = "{coefficient}" }}'

    return (f"[parameters]\nomega = 12.5\n[mass]\nM = {term('M')}\n"
            f"[damping]\nD1 = {term('D1')}\nDG = {term('DG', 'omega')}\n"
            f"[stiffness]\nK1 = {term('K1')}\nKF = {term('KF', 'omega**2 / 100 - 1')}\n")


@pytest.mark.parametrize("kind", ["mtx", "mat", "npz", "hb", "abaqus"])
def test_every_format_reads_the_same_model(tmp_path, kind):
    """The same matrices written in each format read back the same (to the format's own
    precision: Harwell-Boeing writes 16 significant digits), of any symmetry; C(p), K(p) are
    the coefficient-weighted sums."""
    (tmp_path / "model.toml").write_text(_model_text(_write(tmp_path, kind)))
    model = load_foreign_model(tmp_path / "model.toml")
    m = _matrices()
    assert model.n == N and model.parameters == {"omega": 12.5}
    rtol = 1e-15 if kind != "hb" else 1e-14
    for section, names in (("mass", ["M"]), ("damping", ["D1", "DG"]), ("stiffness", ["K1", "KF"])):
        terms = getattr(model, section)
        assert [t.name for t in terms] == names
        for t in terms:
            np.testing.assert_allclose(t.matrix.toarray(), m[t.name], rtol=0, atol=rtol * np.abs(m[t.name]).max())
    omega = 20.0
    k = model.matrix("stiffness", model.values(omega=omega)).toarray()
    np.testing.assert_allclose(k, m["K1"] + (omega ** 2 / 100 - 1) * m["KF"], rtol=0, atol=1e-13 * np.abs(k).max())
    c = model.matrix("damping").toarray()
    np.testing.assert_allclose(c, m["D1"] + 12.5 * m["DG"], rtol=0, atol=1e-13 * np.abs(c).max())
    assert np.abs(model.damping[1].matrix + model.damping[1].matrix.T).max() < 1e-12  # skew as written


def test_coefficients_are_arithmetic_only():
    values = {"omega": 4.0}
    for text, expected in (("omega**2 - 1", 15.0), ("1/omega - 1", -0.75), ("sqrt(omega) * pi", 2 * math.pi),
                           ("exp(-omega)", math.exp(-4.0)), ("-(omega + 2) / 3", -2.0), ("1", 1.0)):
        c = Coefficient(text)
        assert c(values) == pytest.approx(expected, rel=1e-15)
    assert Coefficient("omega**2 - 1").parameters == ("omega",) and Coefficient("2 * pi").parameters == ()
    for bad in ("__import__('os').system('true')", "omega.real", "(lambda: 1)()", "omega if 1 else 2",
                "[1][0]", "abs(omega)", "sqrt(omega, 2)", "True", "'1'", "omega +"):
        with pytest.raises(ValueError):
            Coefficient(bad)


def _good(tmp_path) -> dict[str, str]:
    return _write(tmp_path, "mtx")


@pytest.mark.parametrize("change, message", [
    (lambda d, t: t.replace('K1 = "K1.mtx"', 'K1 = "gone.mtx"'), "[stiffness] K1: "),
    (lambda d, t: t.replace('coefficient = "omega"', 'coefficient = "speed"'), "[damping] DG: coefficient 'speed' uses"),
    (lambda d, t: t.replace('coefficient = "omega"', 'coefficient = "omega."'), "[damping] DG: coefficient"),
    (lambda d, t: (sio.mmwrite(str(d / "K1.mtx"), sp.coo_matrix(np.ones((N, N + 1)))), t)[1], "not square (6 x 7)"),
    (lambda d, t: (sio.mmwrite(str(d / "KF.mtx"), sp.coo_matrix(np.ones((N + 1, N + 1)))), t)[1],
     "[stiffness] KF"),
    (lambda d, t: (sio.mmwrite(str(d / "D1.mtx"), sp.coo_matrix(np.full((N, N), np.nan))), t)[1],
     "NaN or infinite entries"),
    (lambda d, t: t.replace("[mass]\nM = \"M.mtx\"\n", "[mass]\n"), "no [mass] term"),
    (lambda d, t: t.replace("omega = 12.5", 'omega = "fast"'), "[parameters] omega = 'fast'"),
    (lambda d, t: t + "[loads]\nF = \"f.mtx\"\n", "unknown sections ['loads']"),
    (lambda d, t: t.replace('coefficient = "omega"', 'coefficient = "omega", scale = 2'), "unknown keys ['scale']"),
])
def test_bad_model_files_are_refused_naming_the_term_and_the_file(tmp_path, change, message):
    text = change(tmp_path, _model_text(_good(tmp_path)))
    (tmp_path / "model.toml").write_text(text)
    with pytest.raises(ForeignModelError) as info:
        load_foreign_model(tmp_path / "model.toml")
    assert message in str(info.value)


def test_a_matlab_file_of_several_matrices_needs_the_variable(tmp_path):
    sio.savemat(str(tmp_path / "all.mat"), _matrices())
    (tmp_path / "model.toml").write_text('[mass]\nM = "all.mat"\n')
    with pytest.raises(ForeignModelError, match=r"\[mass\] M .*all.mat.*name one as variable"):
        load_foreign_model(tmp_path / "model.toml")


def _rotor(tmp_path) -> None:
    """A symmetric rotor in rotating coordinates: q'' + 2 omega J q' + (k - omega^2) q = 0,
    J = [[0, -1], [1, 0]], unit mass: its eigenvalues are +-i (sqrt k +- omega), split by the
    speed (the gyroscopic closed form)."""
    sio.mmwrite(str(tmp_path / "eye.mtx"), sp.coo_matrix(np.eye(2)))
    sio.mmwrite(str(tmp_path / "j.mtx"), sp.coo_matrix(np.array([[0.0, -1.0], [1.0, 0.0]])), field="real",
                symmetry="skew-symmetric")
    (tmp_path / "rotor.toml").write_text(
        "[parameters]\nomega = 50.0\nk = 4.0e6\n[mass]\nM = \"eye.mtx\"\n"
        "[damping]\nG = { file = \"j.mtx\", coefficient = \"2 * omega\" }\n"
        "[stiffness]\nK = { file = \"eye.mtx\", coefficient = \"k - omega**2\" }\n")


def test_a_gyroscopic_rotor_splits_as_the_closed_form_says(tmp_path):
    from brakefe.analysis.quadratic import quadratic_roots

    _rotor(tmp_path)
    model = load_foreign_model(tmp_path / "rotor.toml")
    for omega in (0.0, 50.0, 700.0):
        roots = quadratic_roots(model, model.values(omega=omega))
        expected = np.sort(np.abs(np.array([2000.0 + omega, 2000.0 - omega])))
        np.testing.assert_allclose(np.sort(roots.eigenvalues.imag), expected, rtol=1e-10)
        assert np.abs(roots.eigenvalues.real).max() < 1e-10 * expected.max()
        assert roots.residuals.max() < 1e-12


def test_the_cea_command_tabulates_a_model_file(tmp_path, capsys):
    """``brakefe cea MODEL.toml --at ... --band ...``: one row per eigenvalue in the band, with
    the parameter values, frequency, real part, damping ratio, stability and residual; a bad
    --at is refused."""
    from brakefe.cli import main

    _rotor(tmp_path)
    out = tmp_path / "out"
    assert main(["cea", str(tmp_path / "rotor.toml"), "--at", "omega=100", "--at", "omega=300,k=1e6",
                 "--band", "0:400", "--out", str(out)]) == 0
    rows = (out / "complex_modes.csv").read_text().splitlines()
    assert rows[0] == ("k,omega,frequency_hz,real_part,damping_ratio,unstable,residual,d_real_part_d_k,"
                       "d_frequency_hz_d_k,d_real_part_d_omega,d_frequency_hz_d_omega")
    table = np.array([[float(v) for v in r.split(",")] for r in rows[1:]])
    freqs = sorted(table[:, 2])
    expected = sorted(f / (2 * math.pi) for f in (2000 - 100, 2000 + 100, 1000 - 300, 1000 + 300)
                      if f / (2 * math.pi) <= 400)
    np.testing.assert_allclose(freqs, expected, rtol=1e-10)
    # 2 pi f = sqrt(k) +- omega: df/dk = 1 / (4 pi sqrt(k)), df/domega = +-1 / (2 pi), no growth
    k, f = table[:, 0], table[:, 2]
    sign = np.sign(2 * math.pi * f - np.sqrt(k))
    np.testing.assert_allclose(table[:, 8], 1 / (4 * math.pi * np.sqrt(k)), rtol=1e-10)
    np.testing.assert_allclose(table[:, 10], sign / (2 * math.pi), rtol=1e-10)
    assert np.abs(table[:, [7, 9]]).max() < 1e-10
    assert "0 unstable" in capsys.readouterr().out
    assert main(["cea", str(tmp_path / "rotor.toml"), "--at", "speed=1", "--out", str(tmp_path / "o2")]) == 2
    assert main(["cea", str(tmp_path / "rotor.toml"), "--at", "omega", "--out", str(tmp_path / "o3")]) == 2


def test_brakefes_own_damped_model_read_back_as_a_foreign_model(tmp_path):
    """The coarse damped reduced model written as MatrixMarket terms (K(mu) = K0 + mu K1,
    D(mu) = D0 + mu D1: the model is affine in mu) and read back: its eigenvalues at mu = 0.3 are
    the damped analysis' roots (1e-9)."""
    from conftest import ROM_CASE, rom_modes

    from brakefe.analysis.damped import damped_roots
    from brakefe.analysis.quadratic import quadratic_roots
    from brakefe.params import with_overrides
    from brakefe.rom.reductors.component_modes import reduce_components

    case = with_overrides(ROM_CASE, ["damping.drum_modal_ratio=0.002", "damping.shoe_modal_ratio=0.002",
                                     "damping.friction_slope_per_mu=-0.005", "damping.lining_pressure=5e5",
                                     "damping.sliding_speed=8"])
    model = reduce_components(case, {"drum": rom_modes("drum", 20), "shoe": rom_modes("shoe", 20)}).model
    k0, d0 = model.stiffness(0.0), model.damping_matrix(0.0)
    terms = {"M": np.eye(model.n), "K0": k0, "K1": model.stiffness(1.0) - k0, "D0": d0,
             "D1": model.damping_matrix(1.0) - d0}
    for name, a in terms.items():
        sio.mmwrite(str(tmp_path / f"{name}.mtx"), sp.coo_matrix(a), precision=17)
    (tmp_path / "brake.toml").write_text(
        "[parameters]\nmu = 0.0\n[mass]\nM = \"M.mtx\"\n[damping]\nD0 = \"D0.mtx\"\n"
        "D1 = { file = \"D1.mtx\", coefficient = \"mu\" }\n[stiffness]\nK0 = \"K0.mtx\"\n"
        "K1 = { file = \"K1.mtx\", coefficient = \"mu\" }\n")
    foreign = load_foreign_model(tmp_path / "brake.toml")
    roots = quadratic_roots(foreign, foreign.values(mu=0.3))
    lam = damped_roots(model, 0.3)
    lam = np.sort_complex(lam[lam.imag > 2 * np.pi])  # above 1 Hz: the near-zero roots of the free
    mine = np.sort_complex(roots.eigenvalues[roots.eigenvalues.imag > 2 * np.pi])  # shoes' motion aside
    assert mine.size == lam.size and np.any(lam.real > 0)
    np.testing.assert_allclose(mine, lam, rtol=0, atol=1e-9 * np.abs(lam).max())
    assert roots.residuals.max() < 1e-12


#: The band of :func:`chain`'s roots [Hz].
CHAIN_BAND = (20.0, 300.0)


@pytest.fixture(scope="module")
def chain(tmp_path_factory):
    """A 400-DOF sparse model (200 pairs of close modes, 20-320 Hz, on a weak chain, each pair
    coupled by a circulatory friction-like term, gyroscopic and light viscous damping) and its
    roots in 20-300 Hz by QZ (the dense solve, once for both LU solvers' walks)."""
    from brakefe.analysis.quadratic import quadratic_roots

    n = 400
    r = np.random.default_rng(7)
    w2 = (2 * np.pi * np.sort(r.uniform(20, 320, n // 2))) ** 2
    k = (sp.diags(np.repeat(w2, 2) * (1 + 0.002 * np.tile([0, 1], n // 2)))
         + sp.diags([np.full(n - 1, -1.0), np.full(n, 2.0), np.full(n - 1, -1.0)], [-1, 0, 1]) * 2e3)
    rows = np.arange(0, n, 2)
    kf = (sp.coo_matrix((np.sqrt(w2) * 20.0, (rows, rows + 1)), shape=(n, n))
          - sp.coo_matrix((np.sqrt(w2) * 20.0, (rows + 1, rows)), shape=(n, n)))
    g = sp.diags([np.ones(n - 1)], [1]) * 0.5
    files = {"M": sp.identity(n), "K": k, "KF": kf, "G": g - g.T, "D": 1e-6 * k}
    folder = tmp_path_factory.mktemp("chain")
    for name, a in files.items():
        sp.save_npz(folder / f"{name}.npz", sp.csr_matrix(a))
    (folder / "chain.toml").write_text(
        "[parameters]\nmu = 0.4\n[mass]\nM = \"M.npz\"\n[damping]\nG = \"G.npz\"\nD = \"D.npz\"\n"
        "[stiffness]\nK = \"K.npz\"\nKF = { file = \"KF.npz\", coefficient = \"mu\" }\n")
    model = load_foreign_model(folder / "chain.toml")
    return model, quadratic_roots(model, band_hz=CHAIN_BAND)



@pytest.mark.parametrize("lu", ["pardiso", "superlu"])
def test_the_sparse_solver_finds_what_the_dense_one_finds(chain, monkeypatch, lu):
    """The :func:`chain` model solved by the shift-invert walk up the band (the dense limit set
    below it; each shift's complex LU by PARDISO and by SuperLU) and by QZ: the same
    eigenvalues in 20-300 Hz, unstable ones among them (1e-9 of the largest), residuals below
    1e-10."""
    import brakefe.analysis.quadratic as quadratic

    model, dense = chain
    monkeypatch.setattr(quadratic, "DENSE_LIMIT", 100)
    if lu == "superlu":
        monkeypatch.setattr(quadratic.pardiso, "available", lambda: False)
    elif not quadratic.pardiso.available():
        pytest.skip("MKL PARDISO is not in this environment")
    walked = quadratic.quadratic_roots(model, band_hz=CHAIN_BAND)
    assert dense.coverage == math.inf and walked.coverage < math.inf
    assert dense.eigenvalues.size > 2 * quadratic.PER_SHIFT  # several shifts were needed
    assert np.any(dense.eigenvalues.real > 0)
    assert walked.eigenvalues.size == dense.eigenvalues.size
    np.testing.assert_allclose(walked.eigenvalues, dense.eigenvalues, rtol=0,
                               atol=1e-9 * np.abs(dense.eigenvalues).max())
    assert walked.residuals.max() < 1e-10 and dense.residuals.max() < 1e-10
    with pytest.raises(ForeignModelError.__mro__[1], match="give the frequency band"):
        quadratic.quadratic_roots(model)


def test_growth_beyond_round_off_is_what_makes_a_root_unstable():
    """A root grows when its real part exceeds the solver's neutral tolerance (1e-9 |lambda| for
    QZ, 1e-6 for the sparse walk) and ten times its residual; a zero mode (|lambda| below the
    rigid bound) never does."""
    from brakefe.analysis.quadratic import SPARSE_NEUTRAL_TOL, QuadraticRoots

    lam = np.array([0.01 + 0.0j, 5e-7 * 1000 + 1000j, 2e-6 * 1000 + 1000j, 1e-8 * 1000 + 1000j])
    res = np.array([1e-17, 1e-12, 1e-12, 1e-8])
    dense = QuadraticRoots({}, lam, np.zeros((1, 4)), res, rigid_below=1.0)
    sparse = QuadraticRoots({}, lam, np.zeros((1, 4)), res, neutral=SPARSE_NEUTRAL_TOL, rigid_below=1.0)
    assert dense.unstable.tolist() == [False, True, True, False]
    assert sparse.unstable.tolist() == [False, False, True, False]
