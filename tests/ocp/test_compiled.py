"""Compiled point functions: same NLP as uncompiled, a safe on-disk cache."""

import dataclasses
import subprocess
import sys

import casadi as ca
import numpy as np
import pytest

from golfpin.ocp import Compiler, Refinement
from golfpin.ocp import examples as P
from golfpin.ocp.compiled import compile_function, external_of
from golfpin.ocp.solver import solve
from tests.helpers import assert_assembled_derivatives_equal_casadis

needs_cc = pytest.mark.skipif(Compiler().compiler() is None, reason="no C compiler")


def _cc(cache_dir, **kwargs) -> Compiler:
    """A compiler into ``cache_dir`` at -O0, at once (the tests check behaviour, not
    speed)."""
    return Compiler(cache_dir=cache_dir, flags=("-O0",), quick_flags=None, **kwargs)


def _small() -> ca.Function:
    x, u = ca.SX.sym("x", 2), ca.SX.sym("u", 1)
    p, t = ca.SX.sym("p", 0), ca.SX.sym("t")
    return ca.Function("tiny_point", [x, u, p, t],
                       [ca.vertcat(x[1] * ca.sin(u[0]), u[0] * x[0] ** 2), x[0] * x[1], t * u],
                       ["x", "u", "p", "t"], ["xdot", "path", "integrand"])


@needs_cc
@pytest.mark.parametrize("name", ["brachistochrone", "two_phase"])
def test_compiled_and_uncompiled_nlps_agree(name, tmp_path):
    """Same objective and solution to 1e-10 on a coarse mesh (same Ipopt iterations)."""
    sols = [solve(getattr(P, name)(), refinement=False, verbose=False, compiler=c)
            for c in (_cc(tmp_path), False)]
    compiled, plain = sols
    assert all(c["status"] == "compiled" for c in compiled.compilation.values())
    assert all(c["status"] == "uncompiled" for c in plain.compilation.values())
    assert compiled.iterations == plain.iterations
    assert compiled.objective == pytest.approx(plain.objective, rel=1e-10, abs=1e-12)
    for ph in compiled.phases:
        a, b = compiled[ph], plain[ph]
        np.testing.assert_allclose(a.state_matrix, b.state_matrix, rtol=0, atol=1e-10)
        np.testing.assert_allclose(a.control_matrix, b.control_matrix, rtol=0, atol=1e-10)


@needs_cc
def test_derivatives_of_the_external_are_the_compiled_ones(tmp_path):
    """The Hessian of lambda' f through the external equals CasADi's own."""
    f = _small()
    ext = compile_function(f, _cc(tmp_path)).function
    z = ca.MX.sym("z", 4)
    lam = ca.MX.sym("lam", 4)
    rng = np.random.default_rng(1)
    zv, lv = rng.normal(size=4), rng.normal(size=4)
    out = []
    for g in (ext, f):
        y = ca.vertcat(*g(z[:2], z[2], ca.MX(0, 1), z[3]))
        h = ca.hessian(ca.dot(lam, y), z)[0]
        out.append(np.asarray(ca.Function("h", [z, lam], [h, ca.jacobian(y, z)])(zv, lv)[0]))
    np.testing.assert_allclose(out[0], out[1], rtol=1e-12, atol=1e-12)


@needs_cc
def test_cache_hit_then_rebuilt_after_truncation(tmp_path):
    settings = _cc(tmp_path)
    # first build in another process, so this one never maps the library it truncates
    code = ("import sys; sys.path.insert(0, '.'); from tests.ocp.test_compiled import _small, _cc;"
            "from golfpin.ocp.compiled import compile_function;"
            f"print(compile_function(_small(), _cc({str(tmp_path)!r})).status)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "compiled"
    (lib,) = tmp_path.glob("tiny_point-*.so")
    size = lib.stat().st_size
    with open(lib, "r+b") as fh:  # truncated in place, as a crash mid-write would leave it
        fh.truncate(size // 2)
    messages = []
    first = compile_function(_small(), settings, notify=messages.append)
    assert first.status == "compiled" and "compiling tiny_point" in messages[0]
    assert lib.stat().st_size == size
    again = compile_function(_small(), settings)
    assert again.status == "cached" and again.path == first.path
    x = [0.3, -0.2]
    assert np.allclose(np.asarray(again.function(x, 0.4, [], 1.5)[0]).ravel(),
                       [-0.2 * np.sin(0.4), 0.4 * 0.09])


@needs_cc
def test_library_without_checksum_is_rebuilt(tmp_path):
    """A library renamed into place by a process that died before writing its
    checksum is not trusted."""
    settings = _cc(tmp_path)
    code = ("import sys; sys.path.insert(0, '.'); from tests.ocp.test_compiled import _small, _cc;"
            "from golfpin.ocp.compiled import compile_function;"
            f"compile_function(_small(), _cc({str(tmp_path)!r}))")
    subprocess.run([sys.executable, "-c", code], check=True)
    (check,) = tmp_path.glob("tiny_point-*.sha256")
    check.unlink()
    assert compile_function(_small(), settings).status == "compiled"


def test_changed_numbers_share_a_library_and_a_changed_structure_gets_its_own(tmp_path):
    """With constants as an input (default) ``2.5 x + sin x`` and ``3.5 x + sin x`` are one
    library, each function computing its own numbers; ``2.5 x sin x`` is another. With
    the constants in the code every changed number is a new library."""
    x = ca.SX.sym("x")
    a = ca.Function("k", [x], [2.5 * x + ca.sin(x)])
    b = ca.Function("k", [x], [3.5 * x + ca.sin(x)])
    c = ca.Function("k", [x], [2.5 * x * ca.sin(x)])
    settings = _cc(tmp_path)
    if settings.compiler() is None:
        pytest.skip("no C compiler")
    ca_, cb, cc = (compile_function(f, settings, derivatives=False) for f in (a, b, c))
    assert ca_.path == cb.path != cc.path and cb.status == "cached"
    for f, comp in ((a, ca_), (b, cb), (c, cc)):
        assert float(comp.function(0.7)) == float(f(0.7))
    plain = _cc(tmp_path / "plain", parametric=False)
    assert (compile_function(a, plain, derivatives=False).path
            != compile_function(b, plain, derivatives=False).path)


def _many_ops() -> ca.Function:
    """Every kind of operation the swing's functions use, constants 0, 1, -2 and others
    among them, two inputs and a sparse output."""
    x, y = ca.SX.sym("x", 3), ca.SX.sym("y", 2)
    e = [ca.sin(0.3 * x[0]) * ca.cos(x[1]) - 1.7 * ca.tanh(x[2] / 2.9),
         ca.if_else(x[0] < 0.25, x[1] ** 2, -2 * y[0]) + ca.fmax(x[2], 0.0) * 1.0,
         ca.sqrt(1.3 + x[0] ** 2) + ca.atan2(y[1], 1.1) + x[1] ** 3.5 + ca.exp(-y[0]),
         ca.log(2.2 + y[1] ** 2) * ca.fabs(x[2] - 0.4) + 7.25 / (1 + x[0] ** 2)]
    sp = ca.Sparsity.lower(2)
    return ca.Function("many", [x, y], [ca.SX(sp, ca.vertcat(e[0], e[1], e[2])), e[3]],
                       ["x", "y"], ["low", "s"])


def test_lifted_constants_compute_the_same_values_bit_for_bit():
    from golfpin.ocp.compiled import lift_constants

    f = _many_ops()
    lifted, values = lift_constants(f)
    assert lifted.n_in() == f.n_in() + 1 and values.size > 5
    assert lifted.sparsity_out(0) == f.sparsity_out(0)
    rng = np.random.default_rng(5)
    for _ in range(50):
        x, y = rng.uniform(-2, 2, 3), rng.uniform(-2, 2, 2)
        for got, want in zip(lifted(x, y, values), f(x, y), strict=True):
            np.testing.assert_array_equal(np.asarray(got), np.asarray(want))
    assert lift_constants(ca.Function("m", [ca.MX.sym("z")], [ca.MX.sym("z") * 0])) is None


@needs_cc
def test_another_design_compiles_nothing_and_keeps_its_own_numbers(tmp_path, monkeypatch):
    """The brachistochrone under two gravities, one after the other in one process:
    the second compiles nothing, each solve meets its own published optimum
    (``tf = 1.8016 s`` at g = 9.80665, dymos; ``tf`` scales as ``1 / sqrt(g)``), and
    the first design's functions still compute the first design's numbers."""
    from golfpin.ocp import LGR, Phase, Problem

    def brachistochrone(g):
        ph = Phase("b", LGR(intervals=10, degree=4))
        ph.state("x", 0.0, 10.0, initial=0.0, final=10.0)
        ph.state("y", 0.0, 10.0, initial=10.0, final=5.0)
        ph.state("v", 0.0, 100.0, initial=0.0)
        ph.control("theta", 0.01, np.pi - 0.01)
        ph.time(initial=0.0, final=(0.5, 10.0))
        ph.dynamics(lambda x, u, p, t: ca.vertcat(x[2] * ca.sin(u[0]), -x[2] * ca.cos(u[0]),
                                                  g * ca.cos(u[0])))
        return Problem([ph], mayer=lambda ep: ep["b"].tf)

    settings = _cc(tmp_path)
    earth = solve(brachistochrone(9.80665), verbose=False, compiler=settings)
    assert earth.objective == pytest.approx(1.8016, abs=5e-5)
    assert all(c["status"] == "compiled" for c in earth.compilation.values())
    libraries = sorted(p.name for p in tmp_path.glob("*.so"))
    mars = solve(brachistochrone(3.711), verbose=False, compiler=settings)
    assert all(c["status"] == "cached" for c in mars.compilation.values())
    assert sorted(p.name for p in tmp_path.glob("*.so")) == libraries
    assert mars.objective == pytest.approx(1.8016 * np.sqrt(9.80665 / 3.711), abs=1e-4)
    # the first design's compiled function, evaluated after the second was loaded
    ps = earth["b"]
    x, u = ps.state_matrix[3], ps.control_matrix[3]
    xdot = np.asarray(ps.function(x, u, [], ps.time[3])[0]).ravel()
    assert xdot[2] == pytest.approx(9.80665 * np.cos(u[0]), rel=1e-14)


@needs_cc
def test_a_later_run_reads_the_constants_index_and_a_bad_index_is_lifted_again(
        tmp_path, monkeypatch):
    import golfpin.ocp.compiled as compiled

    f = _many_ops()
    settings = _cc(tmp_path)
    first = compile_function(f, settings, derivatives=False)
    (index,) = tmp_path.glob("many-*.constants.json")

    def refuse(fun):
        raise AssertionError("lifted again")

    monkeypatch.setattr(compiled, "lift_constants", refuse)
    again = compile_function(f, settings, derivatives=False)
    assert again.status == "cached" and again.path == first.path
    x, y = [0.1, 0.5, -0.3], [0.2, 0.9]
    for got, want in zip(again.function(x, y), f(x, y), strict=True):
        np.testing.assert_array_equal(np.asarray(got), np.asarray(want))
    monkeypatch.undo()
    index.write_text("{not json")
    third = compile_function(f, settings, derivatives=False)
    assert third.status == "cached" and third.path == first.path
    assert float(third.function(x, y)[1]) == float(f(x, y)[1])


def test_no_compiler_falls_back_with_a_notice(tmp_path, capsys):
    messages = []
    c = compile_function(_small(), _cc(tmp_path, command="no-such-cc-golfpin"),
                         notify=messages.append)
    assert c.status == "uncompiled" and c.function.name() == "tiny_point"
    assert len(messages) == 1 and "no C compiler" in messages[0]
    capsys.readouterr()
    sol = solve(P.brachistochrone(), refinement=False, verbose=True,
                                    compiler=_cc(tmp_path, command="no-cc-x"))
    assert sol.success and sol.compilation["brachistochrone"]["status"] == "uncompiled"
    # one notice for the one point function, none for per-point Hessians or Jacobians
    assert capsys.readouterr().out.count("no C compiler") == 1


@needs_cc
def test_refinement_with_compiled_functions_meets_tolerance(tmp_path):
    """The refinement loop reuses the compiled functions on every mesh."""
    settings = Refinement(tolerance=1e-6)
    sol = solve(P.hypersensitive(), refinement=settings, verbose=False,
                                   compiler=_cc(tmp_path))
    assert sol.mesh_converged and len(sol.mesh_history) > 1
    assert sol.objective == pytest.approx(P.KNOWN["hypersensitive"][0], rel=1e-5)
    # one library each for the point function, its per-point Hessian and its per-point
    # Jacobian, for all meshes
    assert len(list(tmp_path.glob("*.so"))) == 3


@needs_cc
@pytest.mark.parametrize("hessian, jacobian", [(True, True), (True, False), (False, True)])
def test_point_library_has_the_derivatives_casadi_needs_only(hessian, jacobian, tmp_path):
    """With the assembled Hessian the point function's library leaves out
    ``jac_adj1_``, with the assembled Jacobian too ``jac_`` (nothing calls them);
    without them CasADi differentiates the external and the library has them; every
    variant gives the uncompiled optimum (the brachistochrone's objective to 1e-10)."""
    import ctypes

    plain = solve(P.brachistochrone(), refinement=False, verbose=False, compiler=False)
    sol = solve(P.brachistochrone(), refinement=False, verbose=False, compiler=_cc(tmp_path),
                                    assembled_hessian=hessian, assembled_jacobian=jacobian)
    assert sol.objective == pytest.approx(plain.objective, rel=1e-10)
    c = next(iter(sol.compilation.values()))
    # the constraint Jacobian is assembled only with the assembled Hessian
    has_jac = not (hessian and jacobian)
    assert c["status"] == "compiled" and c["second_order"] is not hessian
    assert c["jacobian"] is has_jac
    stem = c["library"].rsplit("/", 1)[-1].split("-")[0]  # the point function's name
    lib = ctypes.CDLL(c["library"])
    assert hasattr(lib, stem) and hasattr(lib, f"adj1_{stem}")
    assert hasattr(lib, f"jac_{stem}") is has_jac
    assert hasattr(lib, f"jac_adj1_{stem}") is not hessian


def _solved_refusing(suffix: str, monkeypatch, tmp_path):
    """The brachistochrone uncompiled, and compiled with every function whose name
    ends with ``suffix`` refused by the compiler (left uncompiled)."""
    import golfpin.ocp.solver as solver
    from golfpin.ocp.compiled import Compiled

    real = solver.compile_function

    def refusing(fun, *args, **kwargs):
        if fun.name().endswith(suffix):
            return Compiled(fun, "uncompiled", 0.0, message="refused by the test")
        return real(fun, *args, **kwargs)

    monkeypatch.setattr(solver, "compile_function", refusing)
    plain = solve(P.brachistochrone(), refinement=False, verbose=False, compiler=False)
    sol = solve(P.brachistochrone(), refinement=False, verbose=False, compiler=_cc(tmp_path))
    return plain, sol


@needs_cc
def test_a_jacobian_that_cannot_be_compiled_is_assembled_from_its_source(
        tmp_path, monkeypatch):
    """If the per-point Jacobian fails to compile, the assembled Jacobian uses its SX
    form, which needs nothing of the point library (compiled without ``jac_``): the
    same optimum."""
    from golfpin.ocp.solver import _compile

    plain, sol = _solved_refusing("_jacobian", monkeypatch, tmp_path)
    assert sol.objective == pytest.approx(plain.objective, rel=1e-10)
    c = next(iter(sol.compilation.values()))
    assert c["status"] == "compiled" and c["jacobian"] is False
    # ... and the assembled Jacobian was built on the SX per-point Jacobian
    *_, jacobians = _compile(P.brachistochrone(), _cc(tmp_path), None, second_order=False,
                             hessians=True, jacobians=True)
    assert all(j.is_a("SXFunction") for j in jacobians.values()) and jacobians


@needs_cc
@pytest.mark.parametrize("assembled", [True, False])
def test_the_point_librarys_jacobian_is_asked_for_only_without_the_assembled_one(
        assembled, tmp_path):
    """What CasADi derives from the point external when Ipopt's NLP functions are
    built: with the assembled Jacobian only the reverse sweep ``adj1_`` (for
    ``nlpsol``'s Lagrangian gradient), never ``jac_``; without it ``jac_`` too."""
    from golfpin.ocp import Transcription
    from golfpin.ocp.solver import _compile

    prob = P.brachistochrone()
    functions, _, report, hessians, jacobians = _compile(
        prob, _cc(tmp_path), None, second_order=False, hessians=True, jacobians=assembled)
    meshes = {ph.name: ph.method.mesh() for ph in prob.phases}
    tr = Transcription(prob, meshes, functions=functions, point_hessians=hessians,
                       point_jacobians=jacobians, assembled_jacobian=assembled)
    opts = {"hess_lag": tr.hessian, "print_time": False,
            **({"jac_g": tr.jacobian} if assembled else {})}
    solver = ca.nlpsol("nlp", "ipopt", tr.nlp, opts)  # noqa: F841 - kept alive for the cache
    (name, (fun, _)), = functions.items()
    ext = external_of(fun)  # the library's function (the NLP maps it, constants bound)
    asked = set(ext.cache())
    assert report[name]["jacobian"] is not assembled
    assert f"adj1_{ext.name()}" in asked
    assert (f"jac_{ext.name()}" in asked) is not assembled


@needs_cc
def test_a_hessian_that_cannot_be_compiled_brings_the_second_derivatives_back(
        tmp_path, monkeypatch):
    """If the per-point Hessian fails to compile, the point function is compiled
    again with its second derivatives, so CasADi can differentiate it: the same
    optimum, and the record names the library that was used."""
    import ctypes

    plain, sol = _solved_refusing("_hessian", monkeypatch, tmp_path)
    assert sol.objective == pytest.approx(plain.objective, rel=1e-10)
    c = next(iter(sol.compilation.values()))
    assert c["status"] == "compiled" and c["second_order"] is True and c["jacobian"] is True
    stem = c["library"].rsplit("/", 1)[-1].split("-")[0]
    lib = ctypes.CDLL(c["library"])
    assert hasattr(lib, f"jac_adj1_{stem}") and hasattr(lib, f"jac_{stem}")


@pytest.mark.parametrize("defects", ["differential", "integral"])
@pytest.mark.parametrize("name", sorted(P.BUILDERS))
def test_assembled_hessian_equals_casadis(name, defects):
    """The Lagrangian's Hessian assembled from per-point Hessians equals CasADi's AD
    of the whole NLP (random point and multipliers), for either defect form (the
    integral form's defect multipliers reach the points through ``defect_map``)."""
    from golfpin.ocp import Transcription

    prob = P.BUILDERS[name]()
    tr = Transcription(prob, {ph.name: ph.method.mesh() for ph in prob.phases},
                       defects=defects)
    if tr.hessian is None:
        pytest.skip("named integrals: CasADi's Hessian is used")
    ref = ca.nlpsol("s", "ipopt", tr.nlp, {"print_time": False}).get_function("nlp_hess_l")
    rng = np.random.default_rng(0)
    z = rng.uniform(0.1, 0.4, tr.layout.size)
    lam = rng.normal(size=tr.lbg.size)
    a = np.asarray(ca.densify(ref(z, [], 0.7, lam)))
    b = np.asarray(ca.densify(tr.hessian(z, [], 0.7, lam)))
    np.testing.assert_allclose(b, a, rtol=0, atol=1e-12 * max(1.0, np.max(np.abs(a))))


@pytest.mark.parametrize("defects", ["differential", "integral"])
@pytest.mark.parametrize("name", sorted(P.BUILDERS))
def test_assembled_jacobian_equals_casadis(name, defects):
    """The constraint Jacobian assembled from per-point Jacobians, the linear rows'
    constant part and the events' Jacobian equals CasADi's AD of ``g`` (random point)."""
    from golfpin.ocp import Transcription

    prob = P.BUILDERS[name]()
    tr = Transcription(prob, {ph.name: ph.method.mesh() for ph in prob.phases},
                       defects=defects)
    if tr.jacobian is None:
        pytest.skip("named integrals: CasADi's derivatives are used")
    ref = ca.Function("reference", [tr.nlp["x"]], [ca.jacobian(tr.nlp["g"], tr.nlp["x"])])
    z = np.random.default_rng(0).uniform(0.1, 0.4, tr.layout.size)
    a = np.asarray(ca.densify(ref(z)))
    g, jac = tr.jacobian(z, [])
    b = np.asarray(ca.densify(jac))
    np.testing.assert_allclose(b, a, rtol=0, atol=1e-13 * max(1.0, np.max(np.abs(a))))
    ref_g = ca.Function("g", [tr.nlp["x"]], [tr.nlp["g"]])(z)
    np.testing.assert_array_equal(np.asarray(g), np.asarray(ref_g))


@pytest.mark.parametrize("name", sorted(P.BUILDERS))
def test_endpoint_derivatives_built_once_hold_on_another_mesh(name):
    """The events' and Mayer term's derivatives are differentiated once a problem
    (on symbols of the endpoint quantities) and reused on every mesh: on a second,
    different mesh the assembled Hessian and Jacobian still equal CasADi's AD of
    that mesh's NLP; a new event rebuilds them."""
    from golfpin.ocp import Transcription
    from golfpin.ocp.endpoints import endpoint_derivatives
    from golfpin.ocp.mesh import Mesh

    prob = P.BUILDERS[name]()
    if any(ph.integrals for ph in prob.phases):
        pytest.skip("named integrals: CasADi's derivatives are used")
    first = {ph.name: ph.method.mesh() for ph in prob.phases}
    Transcription(prob, first)
    built = endpoint_derivatives(prob)
    # another mesh: one interval more per phase, a degree more in the last interval
    second = {n: Mesh(tuple(np.linspace(0, 1, m.intervals + 2)),
                      (*[3] * m.intervals, m.degrees[-1] + 1)) for n, m in first.items()}
    tr = Transcription(prob, second)
    assert endpoint_derivatives(prob) is built
    assert_assembled_derivatives_equal_casadis(tr)
    ph = prob.phases[0]
    prob.event(lambda ep: ep[ph.name].tf - ep[ph.name].t0, -1e9, 1e9, name="extra")
    assert endpoint_derivatives(prob) is not built


@needs_cc
def test_functions_compiled_at_once_come_back_in_order_and_compute_their_sources(tmp_path):
    """The solver compiles a problem's functions in parallel (one compiler process per
    core): each result is its own function's library, in the jobs' order."""
    from golfpin.ocp.solver import _compile_jobs

    x = ca.SX.sym("x", 2)
    funs = [ca.Function(f"f{k}", [x], [ca.sin(k * x[0]) * x[1] + k]) for k in range(4)]
    out = _compile_jobs([(f, {"derivatives": False}) for f in funs], _cc(tmp_path), None)
    arg = np.array([0.3, -1.2])
    for f, c in zip(funs, out, strict=True):
        assert c.status == "compiled" and c.path.name.startswith(f.name() + "-")
        assert float(c.function(arg)) == pytest.approx(float(f(arg)), rel=1e-14)


@needs_cc
def test_two_processes_compiling_at_once_leave_a_valid_library(tmp_path):
    code = ("import sys; sys.path.insert(0, '.'); from tests.ocp.test_compiled import _small, _cc;"
            "from golfpin.ocp.compiled import compile_function;"
            f"print(compile_function(_small(), _cc({str(tmp_path)!r})).status)")
    procs = [subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
             for _ in range(2)]
    outs = [p.communicate()[0].strip() for p in procs]
    assert all(p.returncode == 0 for p in procs)
    assert set(outs) <= {"compiled", "cached"}
    c = compile_function(_small(), _cc(tmp_path))
    assert c.status == "cached"
    assert not list(tmp_path.glob(".build-*")) and not list(tmp_path.glob(".*.tmp"))


@needs_cc
def test_functions_of_one_name_and_equal_constants_keep_their_own_structure_when_mapped(
        tmp_path):
    """``3 x + y`` and ``x + 3 y``: one name, the same constants, two libraries; each
    mapped over the points computes itself (the binding is per library and values)."""
    from golfpin.ocp.compiled import mapped

    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    a = compile_function(ca.Function("f", [x, y], [3 * x + y]), _cc(tmp_path),
                         derivatives=False).function
    b = compile_function(ca.Function("f", [x, y], [x + 3 * y]), _cc(tmp_path),
                         derivatives=False).function
    assert float(mapped(a, 1)(1.0, 10.0)) == 13.0
    assert float(mapped(b, 1)(1.0, 10.0)) == 31.0
    np.testing.assert_array_equal(np.asarray(mapped(a, 3)([1, 2, 3], [10, 20, 30])),
                                  [[13, 26, 39]])


@needs_cc
def test_a_function_calling_another_keeps_its_constants_in_the_code(tmp_path):
    """An SX call of a never-inlined function cannot be rebuilt from the instruction
    list: it is compiled with its constants in the code, and computes itself."""
    from golfpin.ocp.compiled import lift_constants

    z = ca.SX.sym("z")
    inner = ca.Function("inner", [z], [ca.sin(z) + 1.5], {"never_inline": True})
    x = ca.SX.sym("x")
    f = ca.Function("outer", [x], [2.5 * inner(x) + 0.1 * x])
    assert lift_constants(f) is None
    c = compile_function(f, _cc(tmp_path), derivatives=False)
    assert c.status == "compiled" and external_of(c.function) is c.function
    assert float(c.function(0.4)) == pytest.approx(2.5 * (np.sin(0.4) + 1.5) + 0.04, rel=1e-15)
    assert not list(tmp_path.glob("outer-*.constants.json"))


@needs_cc
def test_an_index_naming_another_library_is_dropped_and_the_function_still_computes_itself(
        tmp_path):
    import golfpin.ocp.compiled as compiled

    f = _many_ops()
    settings = _cc(tmp_path)
    compile_function(f, settings, derivatives=False)
    (index,) = tmp_path.glob("many-*.constants.json")
    x = ca.SX.sym("x", 3)
    other = compile_function(ca.Function("many", [x, ca.SX.sym("y", 2)], [x[0] * 1.25, x[1]]),
                             settings, derivatives=False)
    other_key = other.path.name[len("many-"):-len(other.path.suffix)]
    compiled._write_index(index, other_key)
    again = compile_function(f, settings, derivatives=False)
    xv, yv = [0.1, 0.5, -0.3], [0.2, 0.9]
    for got, want in zip(again.function(xv, yv), f(xv, yv), strict=True):
        np.testing.assert_array_equal(np.asarray(got), np.asarray(want))
    assert compiled._read_index(index) != other_key  # dropped (and written again later)


@needs_cc
def test_a_library_with_second_derivatives_keeps_its_constants_in_the_code(tmp_path):
    """Second derivatives (or a Jacobian) of every input would cover the constants too
    (the swing's point library 2.1 against 0.7 MB of C): such a library is compiled as
    before, one for each function."""
    x = ca.SX.sym("x")
    a = compile_function(ca.Function("d", [x], [2.5 * ca.sin(x)]), _cc(tmp_path))
    b = compile_function(ca.Function("d", [x], [3.5 * ca.sin(x)]), _cc(tmp_path))
    assert a.path != b.path and external_of(a.function) is a.function
    assert not list(tmp_path.glob("d-*.constants.json"))


def _staged(cache_dir, **kwargs) -> Compiler:
    """The default compiler's flags (-O1 later, behind a quick -O0 build) into
    ``cache_dir``."""
    return Compiler(cache_dir=cache_dir, **kwargs)


def _waiting_swaps(monkeypatch, solver) -> list:
    """Make the solver's swaps deterministic: the first mesh runs on the quick builds,
    and before the second every background build has finished. Returns the list of
    swaps made at each mesh."""
    swaps: list = []
    real = solver._Background.swap

    def waiting(self, *args):
        if swaps:
            for fut in self._futures:
                fut.result()
        before = len(self._pending)
        real(self, *args)
        swaps.append(before - len(self._pending))

    monkeypatch.setattr(solver._Background, "swap", waiting)
    monkeypatch.setattr(solver, "spare_core", lambda: True)
    return swaps


def _values(fun, rng, n=200):
    """``fun`` and its adjoint sweep (when the library has one) at ``n`` random points."""
    out = []
    for _ in range(n):
        args = [rng.uniform(-3, 3, fun.size_in(i)) for i in range(fun.n_in())]
        out.extend(np.asarray(v) for v in fun.call(args))
    return out


@needs_cc
@pytest.mark.parametrize("parametric, derivatives", [(True, False), (False, False),
                                                     (False, True)])
def test_the_quick_build_and_its_optimised_one_compute_the_same_values_bit_for_bit(
        tmp_path, parametric, derivatives):
    """Not in the cache, a function is built quickly and its optimised build is left
    for later: with the default flags the two compute the same values bit for bit, and
    equal to CasADi's own evaluation (what lets the solver swap one for the other
    between two NLPs), their derivatives too; once swapped in, the optimised library is
    what the next compile loads and the quick one is gone from the cache."""
    from golfpin.ocp.compiled import Upgrade

    f = _many_ops()
    settings = _staged(tmp_path, parametric=parametric)
    later: list = []
    quick = compile_function(f, settings, derivatives=derivatives, later=later)
    assert quick.status == "compiled" and len(later) == 1
    (up,) = later
    assert isinstance(up, Upgrade) and not up.path.exists()
    up.build()
    best = up.finish()
    assert best is not None and best.status == "compiled" and best.path == up.path
    assert best.path != quick.path and not quick.path.exists()
    for a, b in ((quick.function, best.function), (best.function, f)):
        for x, y in zip(_values(a, np.random.default_rng(11)),
                        _values(b, np.random.default_rng(11)), strict=True):
            np.testing.assert_array_equal(x, y)
    if derivatives:  # the library's adjoint sweep and Jacobian, as CasADi asks for them
        for member in (lambda g: g.reverse(1), lambda g: g.jacobian()):
            for x, y in zip(_values(member(quick.function), np.random.default_rng(3), 20),
                            _values(member(best.function), np.random.default_rng(3), 20),
                            strict=True):
                np.testing.assert_array_equal(x, y)
    again: list = []
    cached = compile_function(f, settings, derivatives=derivatives, later=again)
    assert cached.status == "cached" and cached.path == best.path and again == []


@needs_cc
def test_an_optimised_build_that_differs_in_a_bit_is_not_swapped_in(tmp_path):
    """With flags that let gcc reorder or fuse arithmetic the optimised build could
    differ from the quick one in its last bits: it is then not swapped in, so a solve's
    iterates never depend on when a background build finished."""
    f = _many_ops()
    later: list = []
    compile_function(f, _staged(tmp_path), derivatives=False, later=later)
    (up,) = later
    up.build()
    x, y = ca.SX.sym("x", 3), ca.SX.sym("y", 2)
    low, s = f(x, y)
    up.quick = ca.Function("many", [x, y], [low, s * (1 + 2.0 ** -52)], ["x", "y"],
                           ["low", "s"])
    assert up.finish() is None


@needs_cc
def test_a_quick_build_that_fails_builds_the_optimised_one_at_once(tmp_path):
    settings = _staged(tmp_path, quick_flags=("-O0", "-fno-such-option-golfpin"))
    for parametric in (True, False):
        later: list = []
        c = compile_function(_many_ops(), dataclasses.replace(settings, parametric=parametric),
                             derivatives=False, later=later)
        assert c.status == "compiled" and later == []
        x, y = [0.1, 0.5, -0.3], [0.2, 0.9]
        for got, want in zip(c.function(x, y), _many_ops()(x, y), strict=True):
            np.testing.assert_array_equal(np.asarray(got), np.asarray(want))


@needs_cc
def test_an_optimised_build_that_fails_leaves_the_quick_one(tmp_path, monkeypatch):
    """A compiler flag that the optimised build cannot take: its builds fail in the
    background, the solve stays on the quick builds on every mesh and meets the
    published optimum."""
    import golfpin.ocp.solver as solver

    swaps = _waiting_swaps(monkeypatch, solver)
    settings = _staged(tmp_path, flags=("-O1", "-fno-such-option-golfpin"))
    sol = solve(P.brachistochrone(), verbose=False, compiler=settings)
    assert len(swaps) > 1 and sum(swaps) > 0  # the failed builds were looked at, dropped
    assert sol.success and all(c["status"] == "compiled" for c in sol.compilation.values())
    assert all("-fno-such" not in (c["library"] or "") for c in sol.compilation.values())
    assert sol.objective == pytest.approx(1.8016, abs=5e-5)  # dymos' published tf


@needs_cc
def test_a_solve_from_an_empty_cache_is_the_same_as_from_a_warm_one(tmp_path, monkeypatch):
    """From an empty cache the solver starts on the quick builds and swaps in the
    optimised ones between meshes as they are ready: the same iterates as a run that
    finds everything optimised in the cache (the same Ipopt iterations and solution to
    the last bit)."""
    import golfpin.ocp.solver as solver

    swaps = _waiting_swaps(monkeypatch, solver)
    settings = _staged(tmp_path)
    cold = solve(P.brachistochrone(), verbose=False, compiler=settings)
    assert swaps[0] == 0 and sum(swaps) > 0  # swapped in after the first mesh
    swaps.clear()
    warm = solve(P.brachistochrone(), verbose=False, compiler=settings)
    assert sum(swaps) == 0 and all(c["status"] == "cached" for c in warm.compilation.values())
    assert cold.success and cold.iterations == warm.iterations
    assert cold.objective == warm.objective
    for ph in cold.phases:
        np.testing.assert_array_equal(cold[ph].state_matrix, warm[ph].state_matrix)
        np.testing.assert_array_equal(cold[ph].control_matrix, warm[ph].control_matrix)
    assert cold.objective == pytest.approx(1.8016, abs=5e-5)  # dymos' published tf


@needs_cc
def test_a_point_library_rebuilt_with_second_derivatives_is_not_downgraded(
        tmp_path, monkeypatch):
    """A per-point Hessian that cannot be compiled brings the point library's second
    derivatives back (compiled at once): the quick build of the library without them
    has no upgrade left to swap in, and the solve is the uncompiled one's."""
    import golfpin.ocp.solver as solver
    from golfpin.ocp.compiled import Compiled

    real = solver.compile_function

    def refusing(fun, *args, **kwargs):
        if fun.name().endswith("_hessian"):
            return Compiled(fun, "uncompiled", 0.0, message="refused by the test")
        return real(fun, *args, **kwargs)

    monkeypatch.setattr(solver, "compile_function", refusing)
    _waiting_swaps(monkeypatch, solver)
    plain = solve(P.brachistochrone(), verbose=False, compiler=False)
    sol = solve(P.brachistochrone(), verbose=False, compiler=_staged(tmp_path))
    c = next(iter(sol.compilation.values()))
    assert c["second_order"] is True and sol.success
    assert sol.iterations == plain.iterations
    assert sol.objective == pytest.approx(plain.objective, rel=1e-12)


@needs_cc
def test_a_process_without_a_core_to_spare_builds_the_optimised_libraries_at_once(
        tmp_path, monkeypatch):
    """A sweep's worker (one per core) sets GOLFPIN_BACKGROUND_COMPILE=0: nothing is
    left for later, every library in the cache is the optimised build."""
    import golfpin.ocp.compiled as compiled
    import golfpin.ocp.solver as solver

    def refuse(up):
        raise AssertionError("a build was left for later")

    monkeypatch.setattr(solver, "build_later", refuse)
    monkeypatch.setattr(compiled, "usable_cores", lambda: 2)
    monkeypatch.setenv("GOLFPIN_BACKGROUND_COMPILE", "0")
    assert not compiled.spare_core()
    sol = solve(P.brachistochrone(), verbose=False, compiler=_staged(tmp_path))
    assert sol.objective == pytest.approx(1.8016, abs=5e-5)  # dymos' published tf
    assert all(c["status"] == "compiled" for c in sol.compilation.values())
    monkeypatch.delenv("GOLFPIN_BACKGROUND_COMPILE")
    assert compiled.spare_core()
    again = solve(P.brachistochrone(), verbose=False, compiler=_staged(tmp_path))
    assert all(c["status"] == "cached" for c in again.compilation.values())
    monkeypatch.setattr(compiled, "usable_cores", lambda: 1)
    assert not compiled.spare_core()
    monkeypatch.setenv("GOLFPIN_BACKGROUND_COMPILE", "maybe")
    with pytest.raises(ValueError, match="GOLFPIN_BACKGROUND_COMPILE"):
        compiled.spare_core()


_EXIT_SCRIPT = """
import sys
import casadi as ca
from golfpin.ocp import Compiler
from golfpin.ocp.compiled import build_later, compile_function


def main(cache, cc):
    x, y = ca.SX.sym("x", 3), ca.SX.sym("y", 2)
    settings = Compiler(cache_dir=cache, command=cc or None)
    out = []
    for k in range(3):  # three builds left for later: one runs, two wait in the queue
        f = ca.Function(f"exiting{k}", [x, y], [ca.sin(x[0]) * y[1] + (1.25 + k) * x[2] ** 2],
                        ["x", "y"], ["o"])
        later = []
        c = compile_function(f, settings, derivatives=False, later=later)
        build_later(later[0])
        out += [str(c.path), str(later[0].path)]
    print(" ".join(out), flush=True)


if __name__ == "__main__":
    if len(sys.argv) > 3:  # in a forked child, which ends without atexit's handlers
        import multiprocessing
        child = multiprocessing.get_context("fork").Process(target=main, args=sys.argv[1:3])
        child.start()
        child.join()
        sys.exit(child.exitcode)
    main(*sys.argv[1:3])
"""


def _hanging_cc(tmp_path):
    """A compiler that builds quick (-O0) libraries and hangs on the optimised ones,
    writing each hanging process's id to a file; (command, pid file)."""
    pids = tmp_path / "cc.pids"
    cc = tmp_path / "cc"
    cc.write_text("#!/bin/sh\n"
                  f'case " $* " in *" -O0 "*) exec {Compiler().compiler()} "$@";; esac\n'
                  f"echo $$ >> {pids}\nexec sleep 120\n")
    cc.chmod(0o755)
    return cc, pids


def _gone(pid: int) -> bool:
    import os
    import time

    for _ in range(100):
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return True
        time.sleep(0.1)
    return False


@needs_cc
@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals and a shell script")
@pytest.mark.parametrize("forked", [False, True])
def test_background_builds_are_finished_when_a_program_ends(tmp_path, forked):
    """A program that ends while its optimised builds run in the background waits for
    them (the queued ones side by side), so that the next run finds them in the
    cache; so does a forked ``multiprocessing`` child, which ends without ``atexit``'s
    handlers."""
    from pathlib import Path

    from golfpin.ocp.compiled import _valid

    done = subprocess.run([sys.executable, "-c", _EXIT_SCRIPT, str(tmp_path), "",
                           *(["fork"] if forked else [])],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    paths = list(map(Path, done.stdout.split()))
    for quick, best in zip(paths[::2], paths[1::2], strict=True):
        assert _valid(best) and not quick.exists()
    assert not list(tmp_path.glob(".build-*"))


def _ctrl_c_default() -> None:
    """In the child before it runs: SIGINT at its default. A shell starts a background
    job (a CI step, ``pytest &``) with SIGINT ignored, and its children inherit that;
    these programs are the user's, at a terminal."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _read_until(fd: int, text: str, proc, seconds: float = 120.0) -> str:
    """What the pseudo-terminal ``fd`` prints, read until ``text`` appears (or the
    program ends, or ``seconds`` pass: then the assertion after fails)."""
    import os
    import select
    import time

    seen, end = "", time.monotonic() + seconds
    while text not in seen and time.monotonic() < end:
        ready, _, _ = select.select([fd], [], [], 0.2)
        if ready:
            try:
                chunk = os.read(fd, 4096)
            except OSError:  # the program closed its end
                break
            seen += chunk.decode(errors="replace")
        elif proc.poll() is not None:
            break
    return seen


@needs_cc
@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals and a pseudo-terminal")
def test_a_ctrl_c_while_a_program_waits_for_its_builds_stops_them(tmp_path):
    """A Ctrl-C while the program waits for its background builds stops them: the
    running compilers are stopped, the queued builds never start, nothing half-built
    is left, the quick builds stay, one line is printed and no traceback. The signal
    is sent once the program says, on its terminal, that it is waiting (so the test
    does not depend on how fast a loaded machine gets there)."""
    import os
    import pty
    import signal
    from pathlib import Path

    from golfpin.ocp.compiled import _valid

    cc, pids = _hanging_cc(tmp_path)
    cache = tmp_path / "cache"
    master, slave = pty.openpty()
    proc = subprocess.Popen([sys.executable, "-c", _EXIT_SCRIPT, str(cache), str(cc)],
                            stdout=subprocess.PIPE, stderr=slave, text=True,
                            preexec_fn=_ctrl_c_default)
    os.close(slave)
    try:
        said = _read_until(master, "finishing 3 optimised build(s)", proc)
        assert "finishing 3 optimised build(s)" in said, said
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=120)
        err = said + _read_until(master, "optimised builds skipped", proc, 10.0)
    finally:
        os.close(master)
    assert proc.returncode == 0, err
    assert "optimised builds skipped" in err and "Traceback" not in err
    paths = list(map(Path, out.split()))
    for quick, best in zip(paths[::2], paths[1::2], strict=True):
        assert _valid(quick) and not best.exists()
    assert not list(cache.glob(".build-*"))
    started = [int(x) for x in pids.read_text().split()]
    assert 1 <= len(started) <= 3 and all(_gone(pid) for pid in started)


_INTERRUPTED_SCRIPT = _EXIT_SCRIPT.replace(
    '    print(" ".join(out), flush=True)\n',
    '    print(" ".join(out), flush=True)\n'
    '    import pathlib, signal, time\n'
    '    while not pathlib.Path(sys.argv[3]).read_text().strip():  # a build hangs\n'
    '        time.sleep(0.05)\n'
    '    signal.raise_signal(signal.SIGINT)  # Ctrl-C while the program still works\n'
    '    time.sleep(60)\n').replace("if len(sys.argv) > 3:", "if len(sys.argv) > 4:")


@needs_cc
@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals and a shell script")
def test_a_program_interrupted_before_its_exit_does_not_wait_for_its_builds(tmp_path):
    """A program that a Ctrl-C ends while it still works (the KeyboardInterrupt it
    does not catch) stops its background builds at exit instead of waiting for them:
    its user asked it to stop (the hanging compiler would hold it 120 s)."""
    from pathlib import Path

    from golfpin.ocp.compiled import _valid

    assert _INTERRUPTED_SCRIPT != _EXIT_SCRIPT
    cc, pids = _hanging_cc(tmp_path)
    pids.write_text("")
    cache = tmp_path / "cache"
    proc = subprocess.Popen([sys.executable, "-c", _INTERRUPTED_SCRIPT, str(cache), str(cc),
                             str(pids)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, preexec_fn=_ctrl_c_default)
    out, err = proc.communicate(timeout=60)
    assert "KeyboardInterrupt" in err and "optimised builds skipped" in err, err
    paths = list(map(Path, out.split()))
    assert len(paths) == 6
    for quick, best in zip(paths[::2], paths[1::2], strict=True):
        assert _valid(quick) and not best.exists()
    assert not list(cache.glob(".build-*"))
    started = [int(x) for x in pids.read_text().split()]
    assert len(started) == 1 and _gone(started[0])


@needs_cc
@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals and a shell script")
def test_an_interrupted_compile_stops_its_compiler_and_builds_resume_after_a_stop(
        tmp_path):
    """A KeyboardInterrupt while a compile runs in the foreground (Ctrl-C, or a
    SIGALRM handler's) stops the compiler before it goes on, and removes the build's
    files; after :func:`stop_builds`, a background build is started again by the
    next :func:`build_later`."""
    import signal

    from golfpin.ocp.compiled import _build, build_later, stop_builds

    cc, pids = _hanging_cc(tmp_path)

    def interrupt(signum, frame):
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGALRM, interrupt)
    signal.setitimer(signal.ITIMER_REAL, 1.0)
    try:
        with pytest.raises(KeyboardInterrupt):
            _build("int f(void) { return 1; }\n", tmp_path / "lib" / "f.so", str(cc), ("-O1",))
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    (pid,) = [int(x) for x in pids.read_text().split()]
    assert _gone(pid) and not list((tmp_path / "lib").glob(".build-*"))

    stop_builds()
    later: list = []
    compile_function(_many_ops(), _staged(tmp_path / "cache"), derivatives=False, later=later)
    (up,) = later
    build_later(up).result(timeout=300)
    assert up.error == "" and up.finish() is not None
