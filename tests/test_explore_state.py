"""The explorer's state without a browser (castor_casadi.explore: library, controls, state): every number
on the page is the library's, every problem a message (tests/test_explore_browser.py drives the page)."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from castor_casadi import stability, static, steady
from castor_casadi.chair import builtin
from castor_casadi.chair.statics import shares_for_centre
from castor_casadi.explore import library
from castor_casadi.explore.controls import controls
from castor_casadi.explore.state import Explorer
from castor_casadi.parameters import ParameterError

CANTED = {"f1.phi_x": 0.08, "f1.phi_y": 0.1, "f1.sigma": 0.03, "f1.L_ey": 0.01}


@pytest.fixture(scope="module")
def canted():
    """The thesis chair with a canted, raked and banked castor, and its picture."""
    e = Explorer(builtin("thesis").with_(**CANTED))
    return e, e.picture()


def test_explore_picture_is_the_library(canted):
    e, pic = canted
    for surface in ("hard", "carpet"):
        want = steady.sweep(e.chair.on(surface), kappa=np.linspace(-1, 1, 81), branch="any")
        got = pic.moment[surface]["design"]
        for key in ("kappa", "M_P", "F_P", "b_P"):
            assert np.array_equal(got[key], want[key], equal_nan=True), key
        ref = pic.moment[surface]["reference"]
        # the reference chair: the castor upright with no lateral trail, pushed from behind (b_P = 0)
        assert pic.reference.castors[0].phi_x == pic.reference.castors[0].L_ey == pic.reference.body.b_P == 0.0
        assert pic.reference.castors[0].L_ex == e.chair.castors[0].L_ex
        assert abs(ref["M_P"][40]) <= 1e-9 and ref["kappa"][40] == 0.0     # upright and centred: no moment
        assert pic.straight[surface].M_P == got["M_P"][40]
    deltas = {c.name: c.delta for c in pic.straight["hard"].castors}
    assert pic.views[0].delta == deltas["f1"]
    pot = pic.potentials["f1"]
    s = static.preferred_orientation(e.chair, delta_run=deltas["f1"], castor="f1")
    assert pot["orientation"] == s
    assert np.allclose(pot["V"], static.potential(e.chair, pot["delta"], "f1")["V"].ravel() - s.V_pref, rtol=0,
                       atol=1e-12)
    assert pic.messages == [m for m in pic.messages if m.level == "info" or m.topic == "stability"]


def test_explore_castor_drawing_to_scale(canted):
    """The castor drawn (the design report's drawing, design.figures.castor_geometry) at the running swivel
    angle: the stem is L_df long along the swivel axis, the rim is r_w around the hub, the contact is on
    the floor under the hub's plane; an upright castor's trail is L_ex exactly, its lateral trail 0."""
    e, pic = canted
    v, c = pic.views[0], e.chair.castors[0]
    assert np.linalg.norm(v.points["F"] - v.points["D"]) == pytest.approx(1000 * c.L_df, abs=1e-9)
    axis = (v.points["G_axis"] - v.points["D"]) / np.linalg.norm(v.points["G_axis"] - v.points["D"])
    stem = (v.points["F"] - v.points["D"]) / np.linalg.norm(v.points["F"] - v.points["D"])
    assert np.allclose(axis, stem, atol=1e-12)                     # F on the swivel axis
    assert math.degrees(math.acos(axis[2])) == pytest.approx(math.degrees(math.acos(
        math.cos(c.phi_x) * math.cos(c.phi_y))), abs=1e-9)         # the axis's tilt from the vertical (A.2)
    radii = np.linalg.norm(v.rim - v.points["A"][:, None], axis=0)
    assert np.allclose(radii, 1000 * c.r_w, rtol=0, atol=1e-9)
    assert v.points["C"][2] == pytest.approx(v.floor, abs=1e-9) and v.points["G_axis"][2] == pytest.approx(v.floor)
    assert v.delta == pic.straight["hard"].castors[0].delta
    upright = library.castor_views(builtin("thesis"), {"f1": 0.0})[0]
    assert upright.mechanical_trail == pytest.approx(50.0, abs=1e-12) and abs(upright.lateral_trail) < 1e-12
    assert upright.mount == (0.44, 0.0)


def test_explore_controls_of_any_chair_in_workshop_units():
    chair = builtin("four_wheel")
    keys = [c.key for c in controls(chair)]
    for castor in ("f1", "f2"):
        assert [k for k in keys if k.startswith(castor + ".")] == [
            f"{castor}.{k}" for k in ("phi_x", "phi_y", "sigma", "L_ex", "L_ey", "L_df")]
    assert {"b_P", "m_wc", "a_G", "b_G", "mu", "v_wc", "kappa_max"} <= set(keys)
    e = Explorer(chair)
    e.set("f2.phi_x", 3.0)
    assert e.chair.component("f2").phi_x == math.radians(3.0) and e.value("f2.phi_x") == pytest.approx(3.0)
    e.set("f1.L_ex", 40.0)
    assert e.chair.component("f1").L_ex == pytest.approx(0.040, abs=1e-15)
    e.set("a_G", 150.0)                                            # shares mode: the shares move G
    assert e.chair.a_G == pytest.approx(0.150, abs=1e-12) and e.chair.b_G == pytest.approx(0.0, abs=1e-12)
    before = e.chair
    with pytest.raises(ParameterError, match=r"stem L_df = 0 mm refused: f1\.L_df = 0\.0 m is outside the allowed "
                                             r"range \(0, inf\)"):
        e.set("f1.L_df", 0.0)
    with pytest.raises(ParameterError, match=r"centre of mass forward a_G = -10 mm refused: G at \(a_G, b_G\) = "
                                             r"\(-10\.0, 0\.0\) mm needs the load shares .*share = -"):
        e.set("a_G", -10.0)
    assert e.chair is before                                       # a refused value changes nothing
    spring = controls(builtin("spring_castor"))
    assert "h_G" in [c.key for c in spring] and len([c for c in spring if c.key.endswith(".phi_x")]) == 3


def test_explore_shares_for_centre():
    thesis = builtin("thesis")
    s = shares_for_centre(thesis, 0.2, 0.03)
    moved = thesis.with_(**s)
    assert (moved.a_G, moved.b_G) == (pytest.approx(0.2, abs=1e-15), pytest.approx(0.03, abs=1e-15))
    assert s["f1.share"] == pytest.approx(0.2 / thesis.castors[0].a_f, abs=1e-15)   # Eq. 8: a_G = P_f a_f1
    four = builtin("four_wheel")
    s = shares_for_centre(four, 0.15, 0.01)
    moved = four.with_(**s)
    assert moved.a_G == pytest.approx(0.15, abs=1e-15) and moved.b_G == pytest.approx(0.01, abs=1e-15)
    # the least change: the change of the shares is orthogonal to every share vector that keeps G in place
    change = np.array([s[f"{c.name}.share"] - c.support.fraction for c in four.components])
    A = np.array([[1.0, c.a_f if hasattr(c, "a_f") else c.a, c.b_f if hasattr(c, "b_f") else c.b]
                  for c in four.components]).T
    null = np.linalg.svd(A)[2][3:]
    assert np.allclose(null @ change, 0.0, atol=1e-14)
    assert shares_for_centre(thesis, 0.0, 0.0)["f1.share"] == 0.0       # G on the axle: no load on the castor


def test_explore_says_every_problem_and_still_draws():
    cases = {"f1.phi_y": (-34.4, "no stable branch"), "kappa_max": (4.0, "turning centre inside the wheelbase"),
             "a_G": (0.0, "lifts off")}
    for key, (value, words) in cases.items():
        e = Explorer(builtin("thesis"))
        e.set(key, value)
        pic = e.picture()
        said = [m.text for m in pic.messages if m.level == "warning"]
        assert any(words in t for t in said), (key, said)
        assert pic.moment["hard"]["design"]["M_P"].size == 81 and np.isfinite(pic.moment["hard"]["design"]["M_P"]).all()
    e = Explorer(builtin("thesis"))
    e.set("f1.phi_x", 10.0)
    e.set("mu", 0.05)
    assert any("|F_t| > mu F_n" in m.text for m in e.picture().messages)
    e = Explorer(builtin("thesis"))
    e.set("f1.L_ex", 0.0)                                          # no steady state at all: said, not raised
    pic = e.picture()
    assert any(m.level == "error" and "did not converge" in m.text for m in pic.messages)
    assert pic.moment["hard"]["design"] is None and len(pic.views) == 1
    spring = Explorer(builtin("spring_castor")).picture()
    topics = {m.topic for m in spring.messages if m.level == "warning"}
    assert {"statics", "stability"} <= topics and spring.potentials is None and spring.hands_off["design"] is None


def test_explore_hands_off_is_the_stability_module():
    chair = builtin("four_wheel")
    speeds = np.linspace(0.3, 1.5, 13)
    h = library.hands_off(chair, speeds)
    ch = stability.with_castor_masses(chair)
    sweep = stability.sweep(ch, "v_wc", speeds)
    assert np.array_equal(h.growth, sweep.growth)
    crit = stability.critical_speeds(ch, speeds, known=sweep)
    assert len(h.critical) == len(crit) == 1
    assert h.critical[0][0] == pytest.approx(crit[0].speed, rel=2e-4) and h.critical[0][1] == crit[0].stabilising
    coarse = library.hands_off(chair, speeds, refine=False)
    assert not coarse.refined and coarse.critical[0][0] == pytest.approx(crit[0].speed, rel=0.05)


def test_explore_slopes_and_tyres():
    """The floor's grade and cross-slope are controls where the chair's floor has them: on a ramp only the
    straight line is drawn (a turn on a slope is not a steady state), and said; realistic tyres give the
    stability its tyres and mounts (castor_casadi.stability.tyres) and, once refined, the flutter speeds."""
    e = Explorer(builtin("thesis"))
    assert {"grade", "cross_slope"} <= {c.key for c in e.controls}
    e.set("grade", 100 / 12)                                       # 1:12
    assert e.chair.environment.grade == pytest.approx(math.atan(1 / 12), abs=1e-15)
    pic = e.picture()
    assert list(pic.moment["hard"]["design"]["kappa"]) == [0.0]
    assert any("only the straight line" in m.text for m in pic.messages)
    want = steady.solve(e.chair.on("hard"), 0.0)
    assert pic.straight["hard"].F_P == pytest.approx(want.F_P, rel=1e-12)
    e = Explorer(builtin("thesis").with_(**{"f1.phi_x": 0.05, "f1.phi_y": 0.1}))
    e.set_tyres("solid")
    e.settings = dataclasses.replace(e.settings, n_speeds=3, n_fine_speeds=5)
    pic = e.picture()
    assert "realistic solid tyres" in pic.hands_off["design"].masses and not pic.hands_off["design"].refined
    hands_off, growth, _ = e.settled()
    assert hands_off["design"].refined and isinstance(hands_off["design"].flutter, tuple)
    assert growth == pytest.approx(pic.growth_now, rel=1e-12)
    with pytest.raises(ParameterError, match="tyres 'wooden' refused"):
        e.set_tyres("wooden")


def test_explore_command_refuses_bad_input_in_one_line(capsys):
    from castor_casadi.cli import main
    assert main(["explore", "--no-browser", "--port", "0"]) == 2
    assert capsys.readouterr().err == ("castor-casadi explore: error: --port = 0: allowed 1 to 65535 "
                                       "(a local TCP port)\n")
    assert main(["explore", "--no-browser", "--chair", "nope"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("castor-casadi explore: error: chair = 'nope' is not a built-in chair")
    assert err.count("\n") == 1


# Panel 1.9 renames Widget.name and button_type (pending deprecations, silent by default); the page passes
# the names Panel 1.4-1.8 take
@pytest.mark.filterwarnings("ignore::PendingDeprecationWarning")
def test_explore_controls_handle_a_move_as_it_arrives():
    """Panel holds a widget's first change of a burst for 50 ms before handling it (Syncable._debounce):
    a quarter of a move's latency (docs/explore.md). Every control of the page, its slider and its number
    box, handles a change as it arrives; Panel's own widgets elsewhere keep their default."""
    pytest.importorskip("panel", reason="the explorer's extra (pip install '.[explore]')")
    import panel as pn

    from castor_casadi.explore.app import Page
    page = Page(builtin("thesis"), "built-in")
    assert page.widgets
    for key, widget in page.widgets.items():
        assert widget._slider._debounce == 0 and widget._value_edit._debounce == 0, key
        for part in (widget._slider, widget._value_edit):
            assert part._change_coroutine.func.__name__ == "_after_reply", key
            assert {"value", "value_throttled"} <= set(part._busy__ignore), key
    assert pn.widgets.FloatSlider(start=0, end=1)._debounce == 50
    assert "value" not in pn.widgets.FloatSlider(start=0, end=1)._busy__ignore


def test_explore_potentials_reused_only_while_their_inputs_stay():
    """A castor's potential depends on its own geometry, masses and load share alone
    (static.potential_inputs): on a two-castor chair a move of f1 recomputes f1's and reuses f2's (the same
    object), and what is reused equals a fresh computation; a value outside the inputs leaves it equal."""
    chair = builtin("four_wheel").with_(**{"f1.phi_x": 0.04, "f2.phi_x": -0.03})
    inputs = static.potential_inputs(chair, "f2")
    assert 0 < len(inputs) < len(chair.to_vector())
    e = Explorer(chair)
    before = e.picture().potentials
    e.set("f1.phi_x", 3.0)
    pic = e.picture()
    after, moved = pic.potentials, pic.chair
    assert after["f2"] is before["f2"] and after["f1"] is not before["f1"]
    delta = {c.name: c.delta for c in pic.straight["hard"].castors}["f2"]
    assert after["f2"]["orientation"] == static.preferred_orientation(moved, delta_run=delta, castor="f2")
    fresh = static.potential(moved, after["f2"]["delta"], "f2")["V"].ravel()
    assert np.array_equal(after["f2"]["V"], fresh - after["f2"]["orientation"].V_pref)
    p, q = np.asarray(chair.to_vector()), np.asarray(moved.to_vector())
    assert not np.array_equal(p, q) and np.array_equal(p[list(inputs)], q[list(inputs)])
    assert library.potential_key(chair, "f2") == library.potential_key(moved, "f2")
    assert library.potential_key(chair, "f1") != library.potential_key(moved, "f1")
    assert not np.allclose(after["f1"]["V"], before["f1"]["V"])      # f1's own cant: its potential changed


@pytest.mark.filterwarnings("ignore::PendingDeprecationWarning")
def test_explore_sends_only_changed_columns():
    """A source whose columns keep their lengths is sent the columns that changed alone (the curvatures of
    a curve are not sent again); a change of length sends them all; equal data send nothing."""
    pytest.importorskip("bokeh", reason="the explorer's extra (pip install '.[explore]')")
    from bokeh.document import Document
    from bokeh.layouts import column

    from castor_casadi.explore.plots import Plots
    plots = Plots(("f1",))
    doc = Document()
    doc.add_root(column(*plots.figures.values()))
    events = []
    doc.on_change(lambda event: events.append(event))
    k = np.linspace(-1, 1, 5)
    plots._set("b_P.hard", {"kappa": k, "b_P": k ** 2})
    plots._set("b_P.hard", {"kappa": k, "b_P": k ** 3})
    plots._set("b_P.hard", {"kappa": k, "b_P": k ** 3})
    plots._set("b_P.hard", {"kappa": k[:3], "b_P": k[:3]})
    mine = [e for e in events if getattr(e, "model", None) is plots.sources["b_P.hard"]]
    cols = [getattr(e, "cols", None) for e in mine]
    assert len(mine) == 3 and cols[1] == ["b_P"] and cols[0] is None and cols[2] is None
    assert np.array_equal(plots.sources["b_P.hard"].data["kappa"], k[:3])
    # a curve of one point is drawn as its marker, a longer one is not
    assert len(plots.sources["b_P.hard.single"].data["kappa"]) == 0
    plots._set("b_P.hard", {"kappa": k[:1], "b_P": k[:1]})
    assert list(plots.sources["b_P.hard.single"].data["kappa"]) == [k[0]]


def test_explore_handles_a_change_once_the_reply_is_out():
    """explore.app._after_reply: a change is handled once no message is being written to the browser (the
    connection's write lock free); with the lock held it waits, then handles the change once."""
    pytest.importorskip("panel", reason="the explorer's extra (pip install '.[explore]')")
    import asyncio
    from types import SimpleNamespace

    from tornado.locks import Lock

    from castor_casadi.explore.app import _after_reply
    handled = []

    async def handle(doc, event_id=None):
        handled.append(event_id)

    async def run():
        lock = Lock()
        conn = SimpleNamespace(_socket=SimpleNamespace(write_lock=lock))
        doc = SimpleNamespace(session_context=SimpleNamespace(session=SimpleNamespace(
            _subscribed_connections=[conn])))
        await lock.acquire()                       # a reply being written
        task = asyncio.ensure_future(_after_reply(handle, doc, event_id="e1"))
        for _ in range(5):
            await asyncio.sleep(0)
        assert handled == []
        lock.release()
        await task
        assert handled == ["e1"]
        await _after_reply(handle, SimpleNamespace(session_context=None), event_id="e2")   # no session
        assert handled == ["e1", "e2"]
    asyncio.run(run())


@pytest.mark.filterwarnings("ignore::PendingDeprecationWarning")
def test_explore_page_freezes_the_heap_and_its_close_unfreezes_it():
    """Once a page is built the server's objects are out of the garbage collector's sight (gc.freeze: no
    full collection of the whole server every 10-20 moves, docs/explore.md); the page's session ending
    gives them back (gc.unfreeze)."""
    pytest.importorskip("panel", reason="the explorer's extra (pip install '.[explore]')")
    import gc

    from bokeh.document import Document
    from bokeh.io import curdoc

    from castor_casadi.explore import app
    from bokeh.io.doc import set_curdoc
    doc, before = Document(), curdoc()
    try:
        set_curdoc(doc)
        gc.unfreeze()
        layout = app.page(builtin("thesis"), "built-in")
        assert layout is not None and gc.get_freeze_count() > 0
        (destroyed,) = doc.session_destroyed_callbacks
        destroyed(None)
        assert gc.get_freeze_count() == 0
    finally:
        gc.unfreeze()
        set_curdoc(before)
