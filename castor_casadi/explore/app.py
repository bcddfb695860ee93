"""The explorer's page (Panel on a Bokeh server): controls, figures, messages and the heavy jobs.

Layout: the chair (a built-in or an uploaded chair file) and the jobs on top; on the left every control
(slider and number box, with its message below it); on the right the messages, the straight line's numbers
and the figures of plots.py. A control's move is applied to the `state.Explorer`, the picture evaluated
and drawn in one held document change (one message to the browser); 1 s after the last move the
stability is refined (its second stage). A refused value is said below its control and the control goes
back to the value in use; the warnings of the design are said below the control that was moved last and
above the figures. The main job and DESIGN.md run in child processes (jobs.py), polled every 0.25 s,
with a progress bar and Cancel. Nothing raised reaches the page or the terminal as a traceback: a failure
is one line on the page.
"""
from __future__ import annotations

import functools
import gc
import html
import io
import logging
import os
import signal
import sys
import tempfile
import time
from pathlib import Path

import panel as pn
from bokeh.io import curdoc

from ..parameters import ParameterError
from . import bokehjs, jobs, library
from .controls import controls as controls_of
from .plots import Plots
from .readout import readout
from .state import EXPECTED, Explorer

#: seconds after the last move before the stability is refined
SETTLE_MS = 1000
POLL_MS = 250
LEVEL_STYLE = {"error": ("#8b1a1a", "#fde8e8"), "warning": ("#7a4b00", "#fff4de"), "info": ("#334", "#eef2f7")}
CONTROL_WIDTH = 330


def _css(key: str) -> str:
    return "control-" + key.replace(".", "-")


def _live(widget) -> None:
    """Handle a control's changes from the browser at once: Panel waits 50 ms (``Syncable._debounce``) before
    it handles the first change of a burst, which gathers a burst's changes into one; here a move is
    handled as it arrives and the changes that arrive while it is handled are gathered into the next (Panel
    keeps only the latest value of each), so a drag still costs one update at a time. 50 ms of every
    move's latency (docs/explore.md). A change is handled once the server's reply to the message that
    carried it is out (`_after_reply`), and without Panel's busy state (its watchers cost 2.5 ms a move;
    the page shows none). Panel has no public option for these: set on the slider and the number box of
    an EditableFloatSlider (where a Panel without them is left as it is)."""
    for part in (getattr(widget, "_slider", None), getattr(widget, "_value_edit", None)):
        if part is not None and hasattr(part, "_debounce") and hasattr(part, "_change_coroutine"):
            part._debounce = 0
            part._change_coroutine = functools.partial(_after_reply, part._change_coroutine)
            if hasattr(part, "_busy__ignore"):      # Panel's busy state (no indicator on this page): 2.5 ms
                part._busy__ignore = list(part._busy__ignore) + ["value", "value_throttled"]


async def _after_reply(handle, doc, event_id=None):
    """``handle(doc, event_id=...)`` (Panel's change coroutine) once no message to the browser is being
    written: Bokeh answers the browser's change with a reply (OK) written under the connection's write
    lock, a loop iteration per part; a change handled while that reply is on its way finds the lock held,
    and Panel then holds every message of the update back for 10 ms before it tries again
    (panel.io.document._dispatch_msgs). Waiting for the lock first costs the reply's few iterations."""
    session = getattr(getattr(doc, "session_context", None), "session", None)
    for conn in getattr(session, "_subscribed_connections", ()):
        lock = getattr(getattr(conn, "_socket", None), "write_lock", None)
        if lock is not None:
            async with lock:
                pass
    await handle(doc, event_id=event_id)


def _message_html(messages) -> str:
    if not messages:
        return ""
    rows = []
    for m in messages:
        fg, bg = LEVEL_STYLE[m.level]
        rows.append(f'<div class="msg msg-{m.level}" style="color:{fg};background:{bg};padding:3px 6px;'
                    f'margin:2px 0;border-radius:3px;font-size:12px">{html.escape(m.level)}: '
                    f'{html.escape(m.text)}</div>')
    return "".join(rows)


class Page:
    """One browser session's page over its own `Explorer`."""

    def __init__(self, chair, source: str, surface: str = "hard"):
        self.explorer = Explorer(chair, source)
        self.explorer.set_surface(surface, initial=True)
        self._quiet = False
        self._generation = 0
        self.last_key = None
        self.refused = {}
        self.job = None
        self.job_kind = ""
        self.optimum = None
        self._poll = None
        self._messages, self._picture = [], None
        self._build()

    # --- layout ------------------------------------------------------------------------------------------
    def _build(self):
        self.title = pn.pane.Markdown("", margin=(0, 10))
        self.builtin = pn.widgets.Select(name="built-in chair", options=list(library.BUILTINS), width=170,
                                         value=self.explorer.chair.name if self.explorer.chair.name in
                                         library.BUILTINS else None)
        self.builtin.param.watch(lambda e: self._guard(self._load_builtin, e.new), "value")
        self.upload = pn.widgets.FileInput(accept=".toml", multiple=False, width=230, css_classes=["chair-upload"])
        self.upload.param.watch(lambda e: self._guard(self._load_upload), "value")
        self.load_message = pn.pane.HTML("", width=400, css_classes=["load-message"])
        self.reset_button = pn.widgets.Button(name="reset to the chair as loaded", width=190, css_classes=["reset"])
        self.reset_button.on_click(lambda e: self._guard(self._reset))
        self.optimise_button = pn.widgets.Button(name="optimise from here", button_type="primary", width=150,
                                                 css_classes=["optimise"])
        self.optimise_button.on_click(lambda e: self._guard(self._start, "optimise"))
        self.report_button = pn.widgets.Button(name="write DESIGN.md", button_type="default", width=140,
                                               css_classes=["write-report"])
        self.report_button.on_click(lambda e: self._guard(self._start, "report"))
        self.cancel_button = pn.widgets.Button(name="Cancel", button_type="warning", width=80, disabled=True,
                                               css_classes=["cancel"])
        self.cancel_button.on_click(lambda e: self._guard(self._cancel))
        self.progress = pn.indicators.Progress(active=False, value=0, max=100, width=160, visible=False,
                                               css_classes=["job-progress"])
        self.job_status = pn.pane.HTML("", width=260, css_classes=["job-status"])
        self.apply_button = pn.widgets.Button(name="use the optimum", button_type="success", width=150,
                                              visible=False, css_classes=["apply-optimum"])
        self.apply_button.on_click(lambda e: self._guard(self._apply_optimum))
        self.save = pn.widgets.FileDownload(callback=self._chair_file, filename="chair.toml",
                                            label="save chair file", button_type="default", width=140,
                                            css_classes=["save-chair"])
        self.report_download = pn.widgets.FileDownload(file=None, filename="DESIGN.zip", width=220, visible=False,
                                                       label="download DESIGN.zip", button_type="success",
                                                       css_classes=["report-download"])
        self.verdict = pn.pane.HTML("", sizing_mode="stretch_width", css_classes=["verdict"])
        self.status = pn.pane.HTML("", width=1220, height=84, css_classes=["status"], styles={"overflow-y": "auto"})
        self.readout = pn.pane.HTML("", width=1220, height=150, css_classes=["readout"],
                                    styles={"overflow-y": "auto"})
        self.floor = pn.widgets.RadioButtonGroup(name="floor", options=list(library.SURFACES),
                                                 value=self.explorer.settings.surface, css_classes=["floor"])
        self.floor.param.watch(lambda e: self._guard(self._set_floor, e.new), "value")
        self.tyres = pn.widgets.Select(name="castor tyres of the stability", options=list(library.TYRES),
                                       value=self.explorer.settings.tyres, width=CONTROL_WIDTH, css_classes=["tyres"])
        self.tyres.param.watch(lambda e: self._guard(self._set_tyres, e.new), "value")
        self.controls_column = pn.Column(width=CONTROL_WIDTH + 20, scroll=True, height=900)
        self.figures = pn.Column()
        header = pn.Row(self.title, self.builtin, pn.Column(pn.pane.HTML("<b>or a chair file</b>", margin=(0, 5)),
                                                            self.upload), self.reset_button, self.load_message)
        jobs_row = pn.Row(self.optimise_button, self.cancel_button, self.progress, self.job_status,
                          self.apply_button, self.save, self.report_button, self.report_download)
        self.layout = pn.Column(header, jobs_row, self.verdict,
                                pn.Row(self.controls_column, pn.Column(self.status, self.readout, self.figures)))
        self._rebuild()

    def _title(self):
        ex = self.explorer
        return f"### castor-casadi explore: chair **{ex.chair.name}** ({html.escape(ex.source)})"

    def _rebuild(self):
        """Controls and figures for the explorer's chair (after a load: its castors may differ)."""
        ex = self.explorer
        self.title.object = self._title()
        self.widgets, self.control_messages = {}, {}
        groups = {}
        for c in ex.controls:
            label = f"{c.label} [{c.unit}]" if c.unit else c.label
            w = pn.widgets.EditableFloatSlider(name=label, start=c.start, end=c.end, step=c.step, value=ex.value(c.key),
                                               width=CONTROL_WIDTH, css_classes=[_css(c.key)], format="0.0[000]")
            w.param.watch(lambda e, key=c.key: self._guard(self._changed, key, e.new), "value")
            _live(w)
            msg = pn.pane.HTML("", width=CONTROL_WIDTH, css_classes=[_css(c.key) + "-message"], margin=(0, 10))
            self.widgets[c.key], self.control_messages[c.key] = w, msg
            groups.setdefault(c.group, []).extend([w, msg])
        cards = []
        for group, items in groups.items():
            if group == "floor":
                items = [self.floor] + items
            if group == "stability":
                items = [self.tyres] + items
            cards.append(pn.Card(*items, title=group, width=CONTROL_WIDTH + 10, collapsible=True))
        self.controls_column.objects = cards
        self.plots = Plots(tuple(c.name for c in ex.chair.castors))
        F = lambda name: pn.pane.Bokeh(self.plots.figures[name])          # noqa: E731
        castors = [F(f"castor.{c}") for c in self.plots.castors]
        self.figures.objects = [pn.Row(F("plan"), F("M_P"), *castors[:1]), pn.Row(F("b_P"), F("V"), F("growth")),
                                *(pn.Row(*castors[i:i + 3]) for i in range(1, len(castors), 3))]
        self.save.filename = f"{ex.chair.name}.toml"
        self.refresh(None)

    # --- events ------------------------------------------------------------------------------------------
    def _guard(self, fn, *args):
        """Run an event handler; a failure is one line on the page (and on the terminal), never a traceback."""
        if self._quiet:
            return
        try:
            fn(*args)
        except Exception as exc:                      # noqa: BLE001 (the page must stay up)
            text = f"{type(exc).__name__}: {exc}" if not isinstance(exc, EXPECTED) else str(exc)
            self.status.object = _message_html([_msg("error", "page", text)])
            print(f"castor-casadi explore: error: {text.splitlines()[0] if text else type(exc).__name__}",
                  file=sys.stderr)

    def _set_widget(self, key, value):
        self._quiet = True
        try:
            self.widgets[key].value = value
        finally:
            self._quiet = False

    def _changed(self, key, value):
        try:
            self.explorer.set(key, value)
        except ParameterError as exc:
            self.refused[key] = f"{exc} (kept {self.explorer.value(key):g})"
            self._set_widget(key, self.explorer.value(key))
            self.control_messages[key].object = _message_html([_msg("error", key, self.refused[key])])
            return
        self.refused.pop(key, None)
        self.refresh(key)

    def _set_floor(self, surface):
        self.explorer.set_surface(surface)
        self.refresh("floor")

    def _set_tyres(self, tyres):
        self.explorer.set_tyres(tyres)
        self.refresh("tyres")

    def refresh(self, key):
        """Evaluate and draw the picture; say its messages; schedule the stability's refinement."""
        t0 = time.perf_counter()
        pic = self.explorer.picture()
        self._messages, self._picture = pic.messages, pic
        self.last_key = key or self.last_key
        with pn.io.hold():
            self.plots.update(pic)
            self.status.object = _message_html(_said(pic.messages))
            self.readout.object = readout(pic)
            for k, pane in self.control_messages.items():
                if k in self.refused:
                    continue
                shown = [m for m in pic.messages if m.level != "info"] if k == self.last_key else []
                pane.object = _message_html(shown)
        if os.environ.get("CASTOR_CASADI_EXPLORE_TIMING"):
            print(f"refresh {1000 * (time.perf_counter() - t0):.1f} ms (compute {pic.compute_ms:.1f} ms)",
                  file=sys.stderr)
        self._generation += 1
        generation = self._generation
        doc = curdoc()
        if doc is not None and doc.session_context is not None:
            doc.add_timeout_callback(lambda: self._guard(self._settle, generation), SETTLE_MS)

    def _settle(self, generation):
        if generation != self._generation:
            return
        hands_off, growth_now, messages = self.explorer.settled()
        with pn.io.hold():
            self.plots.draw_stability(hands_off, growth_now, self.explorer.chair.use.v_wc)
            self._messages = [m for m in self._messages if m.topic != "stability"] + messages
            self.status.object = _message_html(_said(self._messages))
            if self._picture is not None:
                self.readout.object = readout(self._picture, (hands_off, growth_now))

    # --- chairs ------------------------------------------------------------------------------------------
    def _load(self, chair, source, keep_optimum=False):
        """Show another chair: the same controls and figures get its values when its castors and controls
        are the current ones' (no new models in the page), else both are built anew."""
        same = ([c.key for c in self.explorer.controls] == [c.key for c in controls_of(chair)]
                and tuple(c.name for c in chair.castors) == self.plots.castors)
        self.explorer.load(chair, source)
        self.refused, self.last_key = {}, None
        if not keep_optimum:
            self.optimum = None
            self.apply_button.visible = False
        if not same:
            self._rebuild()
            return
        self.title.object = self._title()
        self._quiet = True
        try:
            for c in self.explorer.controls:
                w = self.widgets[c.key]
                w.start, w.end = min(w.start, c.start), max(w.end, c.end)
                w.value = self.explorer.value(c.key)
        finally:
            self._quiet = False
        for pane in self.control_messages.values():
            pane.object = ""
        self.save.filename = f"{chair.name}.toml"
        self.refresh(None)

    def _reset(self):
        self.explorer.reset()
        self._quiet = True
        try:
            self.floor.value = self.explorer.settings.surface
            self.tyres.value = self.explorer.settings.tyres
        finally:
            self._quiet = False
        self._load(self.explorer.loaded, self.explorer.source, keep_optimum=True)

    def _load_builtin(self, name):
        if name and name != self.explorer.chair.name:
            self._load(library.load(name), f"built-in {name}")
            self.load_message.object = ""

    def _load_upload(self):
        if self.upload.value is None:
            return
        name = Path(self.upload.filename or "chair.toml").name
        with tempfile.TemporaryDirectory() as folder:
            path = Path(folder) / name
            path.write_bytes(self.upload.value)
            try:
                chair = library.load(str(path))
            except EXPECTED as exc:
                text = str(exc).replace(str(path), name)
                self.load_message.object = _message_html([_msg("error", "file", text)])
                return
        self._load(chair, f"file {name}")
        self.load_message.object = _message_html([_msg("info", "file", f"loaded {name}: chair {chair.name}")])

    def _chair_file(self):
        return io.BytesIO(self.explorer.chair.to_toml().encode())

    # --- jobs --------------------------------------------------------------------------------------------
    def _start(self, kind):
        if self.job is not None:
            return
        chair = self.explorer.chair
        summary = self.optimum["summary"] if self.optimum and self.optimum.get("chair") == chair else None
        self.job = jobs.start(kind, chair, summary)
        self.job_kind = kind
        self.report_download.visible = False if kind == "report" else self.report_download.visible
        self.cancel_button.disabled = False
        self.optimise_button.disabled = self.report_button.disabled = True
        self.progress.visible, self.progress.active, self.progress.value = True, True, -1
        self.job_status.object = f"{jobs.TITLES[kind]}: starting"
        self._poll = pn.state.add_periodic_callback(lambda: self._guard(self._poll_job), period=POLL_MS)

    def _poll_job(self):
        job = self.job
        if job is None:
            return
        done = job.poll()
        if done is None:
            self.job_status.object = f"{jobs.TITLES[self.job_kind]}: {job.stage} ({job.elapsed:.0f} s)"
            return
        self._finish()
        status, value = done
        if status == "error":
            self.verdict.object = _message_html([_msg("error", self.job_kind, value)])
            self.job_status.object = f"{jobs.TITLES[self.job_kind]}: failed"
        elif self.job_kind == "optimise":
            self.optimum = value
            level = "info" if value["success"] else "warning"
            self.verdict.object = _message_html([_msg(level, "verdict", f"verdict: {value['verdict']}")])
            self.apply_button.visible = value.get("chair") is not None
            self.job_status.object = f"optimise: done in {job.elapsed:.1f} s"
        else:
            self.report_download.file = io.BytesIO(value)
            self.report_download.visible = True
            self.job_status.object = f"DESIGN.md: written in {job.elapsed:.1f} s"
        self.job = None

    def _finish(self):
        if self._poll is not None:
            self._poll.stop()
            self._poll = None
        self.cancel_button.disabled = True
        self.optimise_button.disabled = self.report_button.disabled = False
        self.progress.active, self.progress.visible = False, False

    def _cancel(self):
        if self.job is None:
            return
        self.job.cancel()
        self._finish()
        self.job_status.object = f"{jobs.TITLES[self.job_kind]}: cancelled"
        self.job = None

    def _apply_optimum(self):
        if self.optimum and self.optimum.get("chair") is not None:
            self._load(self.optimum["chair"], f"the optimum from {self.explorer.source}", keep_optimum=True)

    def close(self):
        if self.job is not None:
            self.job.cancel()
            self.job = None


def _said(messages):
    """The messages above the figures: warnings and errors (the information is in the readout)."""
    return [m for m in messages if m.level != "info"]


def _msg(level, topic, text):
    from .state import Message
    return Message(level, topic, text)


def page(chair, source: str, surface: str = "hard"):
    """A new session's page (a failure to build it: the page says so in one line)."""
    try:
        p = Page(chair, source, surface)
    except Exception as exc:                          # noqa: BLE001
        text = f"{type(exc).__name__}: {exc}"
        print(f"castor-casadi explore: error: {text.splitlines()[0]}", file=sys.stderr)
        return pn.pane.HTML(_message_html([_msg("error", "page", f"the page could not be built: {text}")]))
    doc = curdoc()
    if doc is not None:
        doc.on_session_destroyed(lambda context: _closed(p))
        bokehjs.install(doc)
        _settled_heap()
    return p.layout


def _settled_heap() -> None:
    """The server's objects as they are once a page is built (the page's models, the libraries, the
    compiled kernels) moved out of the garbage collector's sight (`gc.freeze`): a full collection then
    looks at what a move made, not at the whole server, which was one pause of 60-120 ms every 10-20
    moves. A closed page's objects go back to it (`_closed`)."""
    gc.collect()
    gc.freeze()


def _closed(p) -> None:
    p.close()
    gc.unfreeze()                 # the closed page's objects collectable again; the rest frozen anew later


def serve(chair, source: str, port: int, show: bool, surface: str = "hard") -> int:
    """Serve the explorer at http://127.0.0.1:PORT/ until Ctrl-C (KeyboardInterrupt, the command line's
    exit status 130)."""
    for name in ("bokeh", "tornado", "panel", "asyncio"):
        logging.getLogger(name).setLevel(logging.CRITICAL)
    os.environ.setdefault("BOKEH_RESOURCES", "server")
    pn.extension(notifications=False)
    pn.config.console_output = "disable"
    url = f"http://127.0.0.1:{port}/"
    try:
        server = pn.serve({"/": lambda: page(chair, source, surface)}, port=port, address="127.0.0.1",
                          websocket_origin=[f"127.0.0.1:{port}", f"localhost:{port}"], show=False, start=False,
                          title=f"castor-casadi explore: {chair.name}", verbose=False)
    except OSError as exc:
        raise ValueError(f"--port {port}: 127.0.0.1:{port}: {exc.strerror or exc}; allowed: a free port") from None
    print(f"castor-casadi explore: serving chair {chair.name} at {url} (Ctrl-C to stop)", flush=True)
    if show:
        import webbrowser
        server.io_loop.add_callback(lambda: webbrowser.open(url))
    interrupted = []

    def on_sigint(signum, frame):           # replaces Panel's handler: stop the loop, then exit 130
        interrupted.append(signum)
        server.io_loop.asyncio_loop.call_soon_threadsafe(server.io_loop.stop)
    signal.signal(signal.SIGINT, on_sigint)
    try:
        server.start()
        server.io_loop.start()
    finally:
        jobs.stop_all()
        server.stop()
    if interrupted:
        raise KeyboardInterrupt
    return 0
