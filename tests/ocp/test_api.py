"""The API contract: statement errors, layout, guesses, warm starts, failures, progress."""

import signal

import casadi as ca
import numpy as np
import pytest

from golfpin.ocp import LGR, Ipopt, Layout, Phase, Problem, ProblemError, Transcription
from golfpin.ocp import examples as P
from golfpin.ocp.guess import initial_guess
from golfpin.ocp.solver import solve


def _cubic_phase(method=None):
    """x' = 3 t^2 (so x = t^3), y' = u, no cost but a Mayer term on y."""
    ph = Phase("cubic", method or LGR(intervals=3, degree=3))
    ph.state("x", initial=0.0)
    ph.state("y", initial=0.0, final=1.0)
    ph.control("u", -5, 5)
    ph.time(initial=0.0, final=2.0)
    ph.dynamics(lambda x, u, p, t: ca.vertcat(3 * t**2, u[0]))
    ph.lagrange(lambda x, u, p, t: u[0] ** 2)
    return ph


# -- statement errors name the variable ----------------------------------------------
def test_lower_above_upper_names_variable():
    ph = Phase("swing")
    with pytest.raises(ProblemError, match=r"state 'theta'.*lower bound 2.0 is above upper"):
        ph.state("theta", 2.0, 1.0)
    with pytest.raises(ProblemError, match=r"control 'tau' initial|control 'tau'"):
        ph.control("tau", 5, -5)
    with pytest.raises(ProblemError, match=r"state 'w' final"):
        ph.state("w", final=(3, 1))
    with pytest.raises(ProblemError, match="declared twice"):
        ph.state("v")
        ph.control("v")


def test_dynamics_of_wrong_size_names_phase_and_states():
    ph = Phase("flight")
    ph.state("x")
    ph.state("z")
    ph.dynamics(lambda x, u, p, t: x[0])
    with pytest.raises(ProblemError, match=r"phase 'flight': dynamics returns 1 values, "
                                           r"expected 2 \(x, z\)"):
        ph.point_function()


def test_casadi_function_inputs_are_checked():
    ph = Phase("flight")
    ph.state("x")
    x, u, p, t = ca.SX.sym("x", 2), ca.SX.sym("u", 0), ca.SX.sym("p", 0), ca.SX.sym("t")
    ph.dynamics(ca.Function("f", [x, u, p, t], [x]))
    with pytest.raises(ProblemError, match=r"input 0 \(x\) of 'f' has 2 elements, expected 1"):
        ph.point_function()
    ph.dynamics(ca.Function("g", [x], [x]))
    with pytest.raises(ProblemError, match="has 1 inputs, expected 4"):
        ph.point_function()


def test_unknown_variable_names_are_rejected():
    ph = _cubic_phase()
    with pytest.raises(ProblemError, match="unknown state 'q'"):
        solve(Problem([ph], mayer=lambda ep: ep["cubic"].final("q")), verbose=False)
    with pytest.raises(ProblemError, match="unknown phase 'swing'"):
        solve(Problem([ph], mayer=lambda ep: ep["swing"].tf), verbose=False)
    ph.guess(time=[0, 2], states={"xx": [0, 8]})
    with pytest.raises(ProblemError, match="unknown state 'xx'"):
        initial_guess(ph, ph.method.mesh())
    with pytest.raises(ProblemError, match="method"):
        Phase("p", method="radau")


def test_lgr_method_is_validated():
    with pytest.raises(ValueError, match="2 degrees given for 3 intervals"):
        LGR(intervals=3, degree=(3, 4))
    m = LGR(intervals=3, degree=(3, 4, 5), breakpoints=(0, 0.2, 0.5, 1)).mesh()
    assert m.points == 12 and m.degrees == (3, 4, 5)
    assert m.nodes()[[0, 3, 7, 12]].tolist() == [0.0, 0.2, 0.5, 1.0]


# -- layout, scaling, guesses ----------------------------------------------------------
def test_layout_pack_and_named_accessors_round_trip():
    prob = P.two_phase()
    meshes = {"a": LGR(2, 3).mesh(), "b": LGR(1, 2).mesh()}
    lay = Layout(prob, meshes)
    xa = np.arange(7.0).reshape(7, 1)
    vals = {"a": {"x": xa, "u": -np.arange(6.0).reshape(6, 1), "t0": 0.0, "tf": 1.0,
                  "p": []},
            "b": {"x": [[9.0], [8.0], [7.0]], "u": [[1.0], [2.0]], "t0": 1.0, "tf": 2.0,
                  "p": []}}
    w = lay.pack(vals)
    assert w.size == lay.size == (7 + 6 + 2) + (3 + 2 + 2)
    np.testing.assert_array_equal(lay.states(w, "a"), xa)
    np.testing.assert_array_equal(lay.controls(w, "b"), [[1.0], [2.0]])
    assert w[lay["b"].t0] == 1.0 and w[lay["b"].tf] == 2.0
    wsym = ca.MX.sym("w", lay.size)
    f = ca.Function("f", [wsym], [lay.x(wsym, "b")])
    np.testing.assert_array_equal(np.asarray(f(w)), [[9.0, 8.0, 7.0]])


def test_automatic_and_user_scaling():
    ph = Phase("s", LGR(2, 2))
    ph.state("a", -1.0, 3.0, initial=0.0)  # auto: scale 4, shift 1
    ph.state("b", initial=0.0, scale=30.0)  # user
    ph.control("c", 0.0, 100.0)  # auto: scale 100, shift 50
    ph.time(0.0, (0.1, 0.6))
    ph.dynamics(lambda x, u, p, t: ca.vertcat(u, x[0]))
    tr = Transcription(Problem([ph], mayer=lambda ep: ep["s"].tf), {"s": ph.method.mesh()})
    s = tr.layout["s"]
    assert tr.scale[s.x.start] == 4.0 and tr.shift[s.x.start] == 1.0
    assert tr.scale[s.x.start + 1] == 30.0 and tr.shift[s.x.start + 1] == 0.0
    assert tr.scale[s.u.start] == 100.0 and tr.shift[s.u.start] == 50.0
    assert tr.scale[s.tf] == pytest.approx(0.5) and tr.shift[s.tf] == pytest.approx(0.35)
    # scaled bounds of a bounded variable are [-1/2, 1/2]
    assert tr.lbz[s.u.start] == -0.5 and tr.ubz[s.u.start] == 0.5


def test_guess_from_samples_and_callable_is_interpolated_on_the_grid():
    ph = _cubic_phase()
    mesh = ph.method.mesh()
    ph.guess(time=[0.0, 1.0, 2.0], states={"x": [0.0, 1.0, 8.0]}, controls=[[1.0], [2.0],
                                                                              [3.0]])
    g = initial_guess(ph, mesh)
    t = 2.0 * mesh.nodes()
    np.testing.assert_allclose(g["x"][:, 0], np.interp(t, [0, 1, 2], [0, 1, 8]))
    np.testing.assert_allclose(g["u"][:, 0], 1.0 + t[:-1])
    assert g["x"][-1, 1] == 1.0  # y: final value fixed -> default guess ends there
    ph.guess(states=lambda t: {"x": t**3}, controls=lambda t: [0.5])
    g = initial_guess(ph, mesh)
    np.testing.assert_allclose(g["x"][:, 0], t**3)
    np.testing.assert_allclose(g["u"][:, 0], 0.5)


# -- solution -----------------------------------------------------------------------
def test_value_interpolates_with_collocation_polynomials():
    """x = t^3 is exact on degree-3 intervals; y' = u with min int u^2 -> u = 1/2."""
    sol = solve(Problem([_cubic_phase()]), verbose=False)
    assert sol.success
    t = np.linspace(0.0, 2.0, 37)
    np.testing.assert_allclose(sol.value("x", t), t**3, atol=1e-10)
    np.testing.assert_allclose(sol.value("y", t), t / 2, atol=1e-9)
    np.testing.assert_allclose(sol.value("u", t), 0.5, atol=1e-9)
    assert sol.value("x", 1.3) == pytest.approx(1.3**3, abs=1e-10)
    assert sol.controls["u"].size == sol.time.size == sol.states["x"].size
    assert sol.resimulate().max_error < 1e-9
    with pytest.raises(ProblemError, match="unknown variable 'z'"):
        sol.value("z", 0.5)


def test_evaluator_is_the_collocation_polynomial_at_one_time():
    """The rest-to-rest transfer (x = 3t^2 - 2t^3, v = 6t - 6t^2, u = 6 - 12t; LGR exact)
    on uneven intervals: the one-time evaluator gives the analytic values, and what
    ``sample`` gives at random times, at every node, on every breakpoint (the interval
    that starts there) and outside [t0, tf] (extrapolated)."""
    ph = Phase("move", LGR(intervals=3, degree=[3, 5, 4], breakpoints=[0.0, 0.2, 0.7, 1.0]))
    x = ph.state("x", initial=0.0, final=1.0)
    v = ph.state("v", initial=0.0, final=0.0)
    u = ph.control("u")
    ph.time(initial=0.0, final=1.0)
    ph.dynamics(lambda X, U, p, t: ca.vertcat(v.of(X), u.of(U)))
    ph.lagrange(lambda X, U, p, t: u.of(U) ** 2)
    sol = solve(Problem([ph]), verbose=False)
    assert sol.success
    ms = sol["move"]
    pair, fx, fu = ms.evaluator(ph.group([v, x])), ms.evaluator("x"), ms.evaluator(u)
    rng = np.random.default_rng(3)
    times = np.concatenate([rng.uniform(0.0, 1.0, 50), ms.time, [0.2, 0.7, 1.0, -0.1, 1.2]])
    for t in times:
        if 0.0 <= t <= 1.0:
            assert fx(t) == pytest.approx(3 * t**2 - 2 * t**3, abs=1e-9)
            assert fu(t) == pytest.approx(6 - 12 * t, abs=1e-7)
        assert isinstance(fx(t), float)
        np.testing.assert_allclose(pair(t), ms.sample(ph.group([v, x]), [t])[0],
                                   rtol=1e-14, atol=1e-15)
        assert fu(t) == pytest.approx(float(ms.sample(u, [t])[0]), rel=1e-14, abs=1e-14)
    ph2 = Phase("k", LGR(1, 2))
    ph2.state("y", initial=0.0)
    ph2.parameter("k", -1.0, 1.0)
    ph2.time(0.0, 1.0)
    ph2.dynamics(lambda X, U, p, t: p)
    s2 = solve(Problem([ph2], mayer=lambda ep: ep["k"].parameter("k") ** 2), verbose=False)
    with pytest.raises(ProblemError, match="reads states and controls"):
        s2["k"].evaluator("k")


def test_parameters_and_event_bounds():
    """x' = p, x(0) = 0, min (p - 3)^2 with the event window 0.5 <= x(1) <= 2 -> p = 2."""
    ph = Phase("par", LGR(2, 2))
    ph.state("x", initial=0.0)
    ph.parameter("p", -10.0, 10.0)
    ph.time(0.0, 1.0)
    ph.dynamics(lambda x, u, p, t: p)
    prob = Problem([ph], mayer=lambda ep: (ep["par"].parameter("p") - 3) ** 2)
    prob.event(lambda ep: ep["par"].final("x"), 0.5, 2.0, name="window")
    sol = solve(prob, verbose=False)
    assert sol.success
    # Ipopt relaxes bounds by bound_relax_factor = 1e-8 of the scaled bound; the event
    # is scaled by 2 (its largest bound), so p may exceed 2 by 2e-8 ...
    assert 2.0 <= sol.parameters["p"] <= 2.0 + 2.0e-8 * (1 + 1e-6)
    # ... and without the relaxation the window holds exactly
    exact = solve(prob, verbose=False, ipopt=Ipopt(options={"bound_relax_factor": 0.0}))
    assert exact.parameters["p"] == pytest.approx(2.0, abs=1e-10)
    assert exact.objective == pytest.approx(1.0, abs=1e-10)


def test_named_integral_in_endpoint_function():
    """int_0^2 x dt with x = t^3 is 4; read through ep[...].integral in an event."""
    ph = _cubic_phase()
    ph.integral("area", lambda x, u, p, t: x[0])
    prob = Problem([ph])
    prob.event(lambda ep: ep["cubic"].integral("area"), -100.0, 100.0, name="area")
    sol = solve(prob, verbose=False)
    assert sol["cubic"].integrals["area"] == pytest.approx(4.0, abs=1e-10)


def test_expand_gives_the_same_solution():
    a = solve(P.moon_lander(), verbose=False, refinement=False)
    b = solve(P.moon_lander(), verbose=False, refinement=False, expand=True)
    assert a.success and b.success
    assert a.objective == pytest.approx(b.objective, abs=1e-10)


def test_dynamics_appear_once_in_the_nlp_graph():
    """With Function.map, the NLP graph does not grow with the number of points."""
    def size(points):
        prob = P.moon_lander(LGR(intervals=4, degree=points))
        tr = Transcription(prob, {"moon_lander": prob.phases[0].method.mesh()})
        return ca.Function("g", [tr.nlp["x"]], [tr.nlp["g"]]).n_nodes()

    assert size(3) == size(8)


def test_warm_start_from_solution_on_another_mesh():
    coarse = solve(P.brachistochrone(LGR(8, 4)), verbose=False, refinement=False)
    cold = solve(P.brachistochrone(LGR(12, 5)), verbose=False, refinement=False)
    warm = solve(P.brachistochrone(LGR(12, 5)), verbose=False, refinement=False,
                                               warm_start=coarse)
    assert warm.success and cold.success
    assert warm.objective == pytest.approx(cold.objective, abs=1e-9)
    assert warm.iterations < cold.iterations


def test_mesh_history_records_each_nlp():
    sol = solve(P.hypersensitive(LGR(3, 3)), verbose=False)
    h = sol.mesh_history
    assert [m.iteration for m in h] == list(range(len(h)))
    assert sum(m.nlp_iterations for m in h) == sol.iterations
    assert all(m.time > 0 and m.status == "Solve_Succeeded" for m in h)
    assert h[0].intervals == {"hypersensitive": 3} and h[0].points == {"hypersensitive": 9}
    assert h[-1].max_error == sol.max_error <= 1e-5
    assert all(0 < m.solver_time < m.time for m in h)
    # exact Hessian of the Lagrangian: Ipopt asked casadi for it
    assert sol.stats["n_call_nlp_hess_l"] > 0


# -- failures -----------------------------------------------------------------------
def test_infeasible_problem_returns_unsuccessful_solution():
    """x' = u, |u| <= 1 cannot take x from 0 to 5 in 1 s."""
    ph = Phase("bad", LGR(3, 3))
    ph.state("x", initial=0.0, final=5.0)
    ph.control("u", -1.0, 1.0)
    ph.time(0.0, 1.0)
    ph.dynamics(lambda x, u, p, t: u)
    ph.lagrange(lambda x, u, p, t: u[0] ** 2)
    sol = solve(Problem([ph]), verbose=False, ipopt=Ipopt(max_iter=200))
    assert not sol.success and not sol.mesh_converged
    assert sol.status in ("Infeasible_Problem_Detected", "Restoration_Failed",
                          "Maximum_Iterations_Exceeded")
    assert "failed" in sol.message and len(sol.mesh_history) == 1
    assert np.all(np.isfinite(sol.states["x"]))


def test_iteration_limit_is_reported_with_last_iterate():
    sol = solve(P.brachistochrone(), verbose=False, ipopt=Ipopt(max_iter=3))
    assert not sol.success and sol.status == "Maximum_Iterations_Exceeded"
    assert sol.iterations == 3 and sol.time.size == 41


def test_ctrl_c_during_ipopt_returns_last_iterate_marked_interrupted():
    seen = []

    def progress(p):
        seen.append(p)
        if p.iteration == 4:
            signal.raise_signal(signal.SIGINT)

    # a process started in the background inherits SIGINT ignored; give this test the
    # handler an interactive Python has, and put back whatever was there
    outer = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        sol = solve(P.brachistochrone(), progress=progress)
        assert sol.status == "interrupted" and not sol.success
        assert seen[-1].iteration == 4 and sol.iterations <= 6
        assert np.all(np.isfinite(sol.states["v"]))
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    finally:
        signal.signal(signal.SIGINT, outer)


def test_progress_printing_and_quiet_mode(capsys):
    solve(P.hypersensitive(), verbose=True, refinement=False, print_every=1)
    out = capsys.readouterr().out
    assert "mesh  0  iter     1  objective" in out and "infeasibility" in out
    assert "mesh iteration 0:" in out
    solve(P.hypersensitive(), verbose=False)
    assert capsys.readouterr().out == ""


def test_progress_reports_objective_and_infeasibility():
    seen = []
    sol = solve(P.hypersensitive(), progress=seen.append, verbose=False, refinement=False)
    assert seen[0].infeasibility > 1e-3 and seen[-1].infeasibility < 1e-9
    assert seen[-1].objective == pytest.approx(sol.objective, rel=1e-9)


def test_ipopt_options_pass_through():
    opts = Ipopt(tol=1e-6, options={"mu_strategy": "adaptive", "max_iter": 7}).to_casadi()
    assert opts["ipopt.tol"] == 1e-6 and opts["ipopt.max_iter"] == 7
    assert opts["ipopt.mu_strategy"] == "adaptive"
    d = Ipopt().to_casadi()
    assert d["ipopt.tol"] == 1e-10 and d["ipopt.max_iter"] == 20000
    assert "ipopt.mu_init" not in d and Ipopt().to_casadi(warm=True)["ipopt.mu_init"] == 1e-6


def test_user_function_errors_name_the_phase_and_function():
    ph = Phase("swing")
    ph.state("a")
    ph.state("b")
    ph.dynamics(lambda x, u, p, t: ca.vertcat(x[0], u[3]))
    with pytest.raises(ProblemError, match=r"phase 'swing': dynamics raised"):
        ph.point_function()
    ph.dynamics(lambda x, u, p, t: ca.vertcat(x[1], -x[0]))
    ph.path(lambda x, u, p, t: ca.vertcat(x[0], x[1]), [0, 1], [1, 0], name="hill")
    with pytest.raises(ProblemError, match=r"path 'hill' bounds\[1\]: lower bound 1.0"):
        ph.point_function()


def test_initial_bounds_outside_state_bounds_are_rejected():
    ph = Phase("swing", LGR(2, 2))
    ph.state("theta", -1.0, 1.0, initial=(2.0, 3.0))
    ph.time(0.0, 1.0)
    ph.dynamics(lambda x, u, p, t: -x)
    with pytest.raises(ProblemError, match=r"state 'theta': its initial bounds"):
        solve(Problem([ph], mayer=lambda ep: ep["swing"].final("theta")), verbose=False)


def test_ocp_imports_no_pinocchio_and_nothing_golf():
    """DESIGN.md layering: ocp/ may use only golfpin's error base class (every name
    it exports loaded, since the package loads its modules on first use)."""
    import ast
    import subprocess
    import sys
    from pathlib import Path

    code = ("import sys, golfpin.ocp; [getattr(golfpin.ocp, n) for n in golfpin.ocp.__all__]; "
            "print(sorted(m for m in sys.modules if m.startswith(('golfpin', 'pinocchio'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=Path(__file__).resolve().parents[2]).stdout
    mods = ast.literal_eval(out)
    assert not [m for m in mods if m.startswith("pinocchio")]
    assert {m for m in mods if not m.startswith("golfpin.ocp")} == {"golfpin", "golfpin.errors"}


def test_handles_address_variables_by_name_and_sample_evaluates_functions():
    """Minimum-energy rest-to-rest transfer: x'' = u, x(0) = 0, x(1) = 1, v = 0 at both
    ends, min int u^2 has x = 3t^2 - 2t^3 and u = 6 - 12t (a cubic: LGR is exact)."""
    ph = Phase("move", LGR(intervals=4, degree=4))
    x = ph.state("x", initial=0.0, final=1.0)
    v = ph.state("v", initial=0.0, final=0.0)
    u = ph.control("u")
    ph.time(initial=0.0, final=1.0)
    pair = ph.group([v, x])  # out of declaration order on purpose
    ph.dynamics(lambda X, U, p, t: ca.vertcat(v.of(X), u.of(U)))
    ph.lagrange(lambda X, U, p, t: u.of(U) ** 2)
    prob = Problem([ph], mayer=lambda ep: 0 * ep["move"].final(x))
    sol = solve(prob, verbose=False)
    assert sol.success
    t = np.linspace(0.0, 1.0, 11)
    ms = sol["move"]
    np.testing.assert_allclose(ms.sample(x, t), 3 * t**2 - 2 * t**3, atol=1e-9)
    np.testing.assert_allclose(ms.sample("u", t), 6 - 12 * t, atol=1e-7)
    both = ms.sample(pair, t)
    assert both.shape == (11, 2)
    np.testing.assert_allclose(both[:, 0], 6 * t - 6 * t**2, atol=1e-9)
    np.testing.assert_allclose(both[:, 1], ms.sample(x, t), atol=0)
    # a function of the phase: the power u v, and a vector-valued one
    np.testing.assert_allclose(ms.sample(lambda X, U, p, tt: u.of(U) * v.of(X), t),
                               (6 - 12 * t) * (6 * t - 6 * t**2), atol=1e-6)
    assert ms.sample(lambda X, U, p, tt: pair.of(X), t).shape == (11, 2)
    with pytest.raises(ProblemError, match="unknown variable 'w'"):
        ms.sample("w", t)
    with pytest.raises(ProblemError, match="one kind"):
        ph.group([x, u])
    other = Phase("other")
    with pytest.raises(ProblemError, match="belongs to phase 'move'"):
        other.handle(x)


def test_endpoint_functions_read_initial_and_final_controls():
    """u0 is the first collocation point's control; uf the last interval's control
    polynomial at the end, as the solution reports it."""
    prob = P.brachistochrone(LGR(intervals=6, degree=4))
    prob.event(lambda ep: ca.vertcat(ep["brachistochrone"].u0, ep["brachistochrone"].uf),
               [0.3, 1.2], [0.3, 1.2], name="control ends")
    sol = solve(prob, refinement=False, verbose=False)
    assert sol.success
    theta = sol.controls["theta"]
    assert theta[0] == pytest.approx(0.3, abs=1e-8)
    assert theta[-1] == pytest.approx(1.2, abs=1e-8)


def test_ocp_module_imports_have_no_circle():
    """The module-level imports inside golfpin.ocp form a DAG (Problem.solve imports the
    solver only when called)."""
    import ast
    from pathlib import Path

    root = Path(__file__).resolve().parents[2] / "golfpin" / "ocp"
    graph = {}
    for path in root.rglob("*.py"):
        mod = ".".join(path.relative_to(root.parents[1]).with_suffix("").parts)
        mod = mod.removesuffix(".__init__")
        tree = ast.parse(path.read_text())
        deps = set()
        for node in tree.body:  # top level only
            if isinstance(node, ast.ImportFrom) and node.module:
                deps.add(node.module)
                if node.module == "golfpin.ocp":  # from golfpin.ocp import lgr
                    deps.update(f"golfpin.ocp.{a.name}" for a in node.names)
            elif isinstance(node, ast.Import):
                deps.update(a.name for a in node.names)
        # the package's __init__ gathers its modules; an edge *to* it is not a dependency
        graph[mod] = {d for d in deps if d.startswith("golfpin.ocp.") and d != mod}
    state = {}

    def visit(m, stack):
        state[m] = "open"
        for d in graph.get(m, ()):
            assert state.get(d) != "open", " -> ".join([*stack, m, d])
            if d not in state:
                visit(d, [*stack, m])
        state[m] = "done"

    for m in graph:
        if m not in state:
            visit(m, [])
