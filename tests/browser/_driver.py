"""Moving an explorer's controls in the page and judging whether its plot changed.

An explorer's figure (``figure_view.js``) is a background PNG of the static
layer and a canvas with the moving parts; every update the kernel finishes
sends a frame, whose number the figure shows in ``data-frame`` once it is drawn.
Three facts shape this code:

* A frame that does not arrive means the update raised or was never made: the
  kernel's activity (REST API) says when the change was processed, and
  JupyterLab's log console, where a widget callback's traceback lands (not in
  the cell), says whether it raised.
* The picture is judged in the page: the figure's two layers composited as the
  page shows them (background, then canvas, on white) and compared with the
  last stable picture there, pixel for pixel at the device pixel ratio. A
  screenshot and its PNG round trip cost about ten times more per move (0.4 s
  on a quiet machine, 1.5 s on a busy one); the composite is checked against a
  real screenshot of the same state once per explorer (``check_composite``).
* Some controls legitimately change nothing in the start state (with a dynamic
  index of 1 a front step leaves the rear of the half car at rest, so its rear
  parameters cannot show). Such a control is tried again with each other
  control moved in turn, and fails only if it never changes the plot.
"""

from __future__ import annotations

import io
import re
import time
from dataclasses import dataclass, field

import pytest
from PIL import Image, ImageChops

from .conftest import ARTIFACTS

POLL = 0.05                   # s
IMAGE_TIMEOUT = 30.0          # s, one explorer update, including the PNG's round trip
IMAGE_GRACE = 2.0             # s, for the PNG to arrive after the kernel went idle
MIN_VISIBLE_FRACTION = 5e-4   # of pixels, in a control's largest change: visible
MIN_INK_FRACTION = 5e-3       # of pixels not white: the plot is not blank
MAX_COMPOSITE_DIFFERENCE = 1e-3  # of pixels: the page's composite against a screenshot
MAX_ARROW_STEPS = 50          # to step a SelectionSlider back to its start
LOG_ITEM = "#jp-main-statusbar .jp-LogConsoleStatusItem"


def poll(condition, timeout: float):
    """Call ``condition()`` until it returns something truthy (returned); None on timeout."""
    deadline = time.monotonic() + timeout
    while True:
        value = condition()
        if value or time.monotonic() > deadline:
            return value or None
        time.sleep(POLL)


def wait_for(condition, timeout: float, what: str):
    """Like :func:`poll`, but a timeout fails the test."""
    value = poll(condition, timeout)
    if value is None:
        pytest.fail(f"timed out after {timeout:.0f} s waiting for {what}", pytrace=False)
    return value


# --- images ----------------------------------------------------------------------
def embedded_difference(png_small: bytes, png_large: bytes, reach: int = 3) -> float:
    """Fraction of the pixels of ``png_small`` that differ clearly (a channel by
    more than 32 of 255) from the best-matching window of ``png_large`` at most
    ``reach`` pixels from its top left corner (an element's screenshot is its box
    rounded out to whole CSS pixels, a pixel or two more)."""
    small, large = (Image.open(io.BytesIO(png)).convert("RGB") for png in (png_small, png_large))
    best = 1.0
    for dy in range(min(reach, large.height - small.height) + 1):
        for dx in range(min(reach, large.width - small.width) + 1):
            window = large.crop((dx, dy, dx + small.width, dy + small.height))
            diff = ImageChops.difference(window, small).convert("L").point(
                lambda v: 255 if v > 32 else 0)
            best = min(best, diff.histogram()[255] / (small.width * small.height))
    return best


def keep_images(what: str, *pngs: bytes) -> str:
    """Save images for a failure report (pytest's numbered temp dirs get pruned)."""
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    stem = re.sub(r"[^\w.-]+", "_", what)[:80]
    paths = [ARTIFACTS / f"{stem}-{i}.png" for i in range(len(pngs))]
    for path, png in zip(paths, pngs):
        path.write_bytes(png)
    return ", ".join(map(str, paths))


# --- controls --------------------------------------------------------------------
class Node:
    """A page element held by its handle, with the few Locator calls the driver
    makes (``locator``, ``count``, ``evaluate``, ``press``, ...), each of which
    searches only below this element.

    A Playwright locator finds its element again at every call, searching the whole
    document and every shadow root in script (JupyterLab's toolbars are web
    components): 20-25 ms per call in a lesson page with every cell in the DOM (18,000
    elements), against 1.5 ms on a handle, and a move makes 8-10 such calls. The
    explorer's elements stay in place while it is moved (ipywidgets updates its
    views, it does not replace them).
    """

    def __init__(self, handle):
        self.handle = handle

    def locator(self, selector: str) -> "Node":
        """The first element below this one matching ``selector`` (count() 0 if none)."""
        return Node(self.handle.query_selector(selector) if self.handle else None)

    def all(self, selector: str) -> list["Node"]:
        return [Node(h) for h in self.handle.query_selector_all(selector)]

    def count(self) -> int:
        return 0 if self.handle is None else 1

    def __getattr__(self, name):  # evaluate, press, fill, input_value, inner_text, ...
        return getattr(self.handle, name)


def is_dropdown(control) -> bool:
    return control.locator("select").count() > 0


def control_value(control) -> str:
    """What the control shows: a slider's value box, a dropdown's selection."""
    if is_dropdown(control):
        return control.locator("select").input_value()
    return control.locator(".suspension-readout input").input_value().strip()


def control_name(control) -> str:
    return control.locator(".suspension-label").inner_text().strip()


def is_disabled(control) -> bool:
    return "suspension-disabled" in (control.get_attribute("class") or "")


def slider_position(slider) -> str:
    return slider.locator(".noUi-handle").get_attribute("aria-valuenow")


# control_value and slider_position in one round trip to the page (state is read
# before and after every move: four locator calls cost about 0.1 s on a busy machine).
_STATE = """control => {
    const figure = control.closest(".suspension-explorer").querySelector(".suspension-figure");
    const src = figure.dataset.frame && figure.dataset.background
        ? figure.dataset.frame + ":" + figure.dataset.background : null;
    const select = control.querySelector("select");
    if (select) return [select.value, null, src];
    const readout = control.querySelector(".suspension-readout input");
    const handle = control.querySelector(".noUi-handle");
    return [readout.value.trim(), handle.getAttribute("aria-valuenow"), src];
}"""


def state(control) -> tuple:
    """Readout and handle position (either may hide a small change by rounding),
    and the frame its figure shows (``ExplorerDriver.picture``'s ``src``)."""
    return tuple(control.evaluate(_STATE))


# The figure's picture, judged in the page. Resolves once the figure shows a frame
# other than ``oldSrc`` (any, if null) and that frame has stayed for two reads 50
# ms apart: the two layers composited on white (as the page paints them, at the
# canvas' resolution, the device pixel ratio), compared with the picture this
# function kept for the figure last time (fraction of pixels of which a channel
# differs by more than 32 of 255, as ``embedded_difference``), and kept for the next
# call. ``ink``: fraction of pixels whose gray level (ITU-R 601, as PIL's "L") is
# below 240. Also the log console's count (a traceback raised in an update).
_PICTURE = """async (figure, [oldSrc, timeoutMs]) => {
    const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
    const src = () => figure.dataset.frame && figure.dataset.background
        ? figure.dataset.frame + ':' + figure.dataset.background : null;
    const deadline = performance.now() + timeoutMs;
    const log = () => {
        const item = document.querySelector('%s');
        return item ? item.innerText.trim() : '';
    };
    while (true) {
        let now = src();
        while (!now || now === oldSrc) {
            if (performance.now() > deadline) return {src: now, arrived: false, log: log()};
            await sleep(20);
            now = src();
        }
        await sleep(50);
        if (src() !== now) continue;
        const img = figure.querySelector('img'), canvas = figure.querySelector('canvas');
        await img.decode().catch(() => null);
        await new Promise((r) => requestAnimationFrame(() => setTimeout(r, 0)));
        const w = canvas.width, h = canvas.height;
        const ctx = new OffscreenCanvas(w, h).getContext('2d', {willReadFrequently: true});
        ctx.fillStyle = '#fff';
        ctx.fillRect(0, 0, w, h);
        ctx.drawImage(img, 0, 0, w, h);
        ctx.drawImage(canvas, 0, 0);
        if (src() !== now) continue;   // a frame came while compositing
        const pixels = ctx.getImageData(0, 0, w, h).data;
        const last = figure.__suspensionPicture;
        let changed = 0, ink = 0;
        const same = last && last.length === pixels.length;
        for (let i = 0; i < pixels.length; i += 4) {
            const r = pixels[i], g = pixels[i + 1], b = pixels[i + 2];
            if ((r * 299 + g * 587 + b * 114) / 1000 < 239.5) ink++;
            if (same && (Math.abs(r - last[i]) > 32 || Math.abs(g - last[i + 1]) > 32
                         || Math.abs(b - last[i + 2]) > 32)) changed++;
        }
        figure.__suspensionPicture = pixels;
        const n = pixels.length / 4;
        return {src: now, arrived: true, changed: same ? changed / n : 1.0, ink: ink / n,
                width: w, height: h, log: log()};
    }
}""" % LOG_ITEM


# Scroll an element into view and resolve once its box has kept its place for three
# animation frames. JupyterLab's default windowing ("contentVisibility") lays out and
# paints only the cells near the viewport; a cell scrolled into view takes its real height
# a frame or two later and moves the cells below it, so a screenshot taken at once (as
# Playwright's, which scrolls and then captures) would show what is now where the
# explorer was.
_SETTLE = """async (element, timeoutMs) => {
    const frame = () => new Promise((r) => requestAnimationFrame(() => r()));
    const deadline = performance.now() + timeoutMs;
    let last = null, same = 0;
    element.scrollIntoView({block: 'center'});
    while (same < 3 && performance.now() < deadline) {
        await frame();
        const r = element.getBoundingClientRect();
        const now = [r.top, r.left, r.width, r.height].join(' ');
        if (now === last) { same++; continue; }
        same = 0;
        if (last !== null) element.scrollIntoView({block: 'center'});
        last = now;
    }
    return same >= 3;
}"""


def options(dropdown) -> list[str]:
    return dropdown.evaluate("c => [...c.querySelectorAll('option')].map((o) => o.value)")


@dataclass
class ExplorerDriver:
    """Drives one explorer; ``read`` is its figure's last stable picture as
    ``_PICTURE`` returns it (``src``: frame and background numbers, ``ink``...)."""

    page: object
    server: object      # conftest.LabServer
    notebook: str       # the served notebook's name, to find its kernel
    explorer: object    # locator of the explorer's VBox (then held as a Node)
    read: dict = None
    notes: list = field(default_factory=list)  # controls visible only in another state
    helped: list = field(default_factory=list)  # (control, option) that made one visible

    def __post_init__(self):
        self.explorer = Node(self.explorer.element_handle())
        self.image = self.explorer.locator(".suspension-figure")
        self.settle()
        self.read = self.picture()

    def settle(self) -> None:
        """Scroll the explorer into view and wait until it stays put (``_SETTLE``; if it
        never does, the screenshot or the picture after this fails and says so)."""
        self.explorer.evaluate(_SETTLE, 1e3 * IMAGE_TIMEOUT)

    # -- observing ----------------------------------------------------------------
    def picture(self, old_src=None, timeout: float = IMAGE_TIMEOUT, required: bool = True):
        """The stable picture of a frame other than ``old_src`` (see ``_PICTURE``);
        with ``required``, no such frame within ``timeout`` [s] fails the test,
        else the result says ``arrived: False``."""
        read = self.image.evaluate(_PICTURE, [old_src, 1e3 * timeout])
        if required and not read["arrived"]:
            pytest.fail(f"timed out after {timeout:.0f} s waiting for a stable explorer image",
                        pytrace=False)
        return read

    def screenshot(self) -> bytes:
        """A screenshot of the figure (for a failure report, and ``check_composite``)."""
        return self.image.screenshot(animations="disabled")

    def check_composite(self) -> None:
        """The page's composite of the current frame (what the moves are judged on)
        against a real screenshot of the figure: the same picture."""
        self.settle()
        png = self.screenshot()
        composite = self.image.evaluate(
            "f => new Promise((resolve) => { const w = f.querySelector('canvas').width,"
            " h = f.querySelector('canvas').height; const c = new OffscreenCanvas(w, h);"
            " const ctx = c.getContext('2d'); ctx.fillStyle = '#fff'; ctx.fillRect(0, 0, w, h);"
            " ctx.drawImage(f.querySelector('img'), 0, 0, w, h);"
            " ctx.drawImage(f.querySelector('canvas'), 0, 0);"
            " c.convertToBlob({type: 'image/png'}).then((b) => b.arrayBuffer())"
            ".then((a) => resolve(Array.from(new Uint8Array(a)))); })")
        difference = embedded_difference(bytes(composite), png)
        assert difference <= MAX_COMPOSITE_DIFFERENCE, (
            f"{self.notebook}: the page's composite of the figure differs from a screenshot "
            f"in {difference:.2%} of its pixels; images: "
            f"{keep_images('composite-' + self.notebook, png, bytes(composite))}")

    def kernel(self) -> dict:
        """This notebook's kernel model (``last_activity``, ``execution_state``)."""
        for session in self.server.api("GET", "/api/sessions"):
            if session["path"] == self.notebook:
                return session["kernel"]
        pytest.fail(f"no kernel session for {self.notebook}", pytrace=False)

    def check_log(self, what: str, count: str | None = None) -> None:
        """Fail if a widget callback wrote to the log console (a traceback, usually);
        ``count``: the log item's text if already read."""
        item = self.page.locator(LOG_ITEM)
        if count is None:
            count = item.inner_text().strip() if item.count() else ""
        if count not in ("", "0"):
            item.click()  # opens the log console, to quote it
            panel = self.page.locator(".jp-LogConsolePanel")
            text = panel.inner_text() if poll(lambda: panel.count(), 5.0) else "(not shown)"
            pytest.fail(f"the explorer's update wrote to JupyterLab's log console (a traceback "
                        f"or a warning) after {what}:\n{text}", pytrace=False)

    # -- acting -------------------------------------------------------------------
    def change(self, control, action, how: str, check: bool = True):
        """Do ``action()``; return the fraction of pixels that changed, None if the
        value did not change (PageUp at the top). With ``check``, a new image
        must not be blank."""
        old, mark = state(control), self.kernel()["last_activity"]
        if old[2] != self.read["src"]:  # a late frame from before
            self.read = self.picture()
        action()
        if not poll(lambda: state(control)[:2] != old[:2], 2.0):
            return None
        what = f"{control_name(control)} {old[0]} -> {control_value(control)} ({how})"
        read = self.picture(self.read["src"], IMAGE_GRACE, required=False)
        if not read["arrived"]:
            # No frame yet: wait for the kernel to finish with the change; a
            # frame may still come, or the update raised (the log console says).
            def processed():
                kernel = self.kernel()
                return kernel["last_activity"] != mark and kernel["execution_state"] == "idle"

            wait_for(processed, IMAGE_TIMEOUT, f"the kernel to process {what}")
            read = self.picture(self.read["src"], IMAGE_GRACE, required=False)
        self.check_log(what, read["log"])
        if not read["arrived"]:
            pytest.fail(f"no new frame after {what}, and nothing in the log console",
                        pytrace=False)
        self.read = read
        assert not check or read["ink"] > MIN_INK_FRACTION, (
            f"blank plot after {what}; image: {keep_images(what, self.screenshot())}")
        return read["changed"]

    def set_to(self, control, value: str, position: str | None) -> None:
        """Back to ``value`` (a slider also to handle ``position``)."""
        if state(control)[:2] == (value, position) or is_disabled(control):
            return
        if is_dropdown(control):
            select = control.locator("select")
            self.change(control, lambda: select.select_option(value), "restore", check=False)
            return
        handle = control.locator(".noUi-handle")
        readout = control.locator(".suspension-readout input")

        def type_value():
            # Typing into the value box is how a student enters an exact number.
            readout.fill(value)
            readout.press("Enter")

        if re.fullmatch(r"[-+0-9.eE\u2212]+|[A-Z]", value):
            self.change(control, type_value, "restore", check=False)
        # A SelectionSlider ignores typed text: step it back with the arrow keys
        # (and any slider whose rounded readout did not hit the start exactly).
        for _ in range(MAX_ARROW_STEPS):
            now = slider_position(control)
            if now == position:
                break
            key = "ArrowRight" if float(now) < float(position) else "ArrowLeft"
            self.change(control, lambda: handle.press(key), key, check=False)
        assert (slider_position(control), control_value(control)) == (position, value), (
            f"could not set {control_name(control)} back to {value}")

    def moves(self, control) -> list:
        """Every change to try: a slider's step (PageUp, else PageDown), its ends,
        a dropdown's every other option. Returns the changed fractions."""
        if is_dropdown(control):
            select, start = control.locator("select"), control_value(control)
            changes = [self.change(control, lambda: select.select_option(o), f"option {o}")
                       for o in options(control) if o != start]
            assert None not in changes, f"dropdown {control_name(control)} ignores a choice"
            return changes
        if is_disabled(control):
            return []  # does nothing in this state (the explorer says why)
        handle = control.locator(".noUi-handle")
        step = (self.change(control, lambda: handle.press("PageUp"), "PageUp")
                or self.change(control, lambda: handle.press("PageDown"), "PageDown"))
        ends = [self.change(control, lambda: handle.press(k), k) for k in ("End", "Home")]
        changes = [c for c in [step, *ends] if c is not None]
        assert len(changes) >= 2, f"slider {control_name(control)} hardly moves"
        return changes

    def exercise(self, control, others) -> None:
        """Move ``control`` and back; if its plot never changes visibly, try again
        in other states: each of ``others`` moved (and set back) in turn.

        A control disabled in the start state (unused by the chosen road) is not
        moved there; and the state that made an earlier control show is tried
        first (the rear parameters of the half car all need a road that reaches
        the rear wheel), which saves most retries without skipping any state."""
        name = control_name(control)
        start_state = [] if is_disabled(control) else [(None, None)]
        tried = sorted(self.variations(others),
                       key=lambda v: (control_name(v[0]), v[1]) not in self.helped)
        for other, option in [*start_state, *tried]:
            if other is not None:
                other_start = state(other)[:2]
                self.nudge(other, option)
            start = state(control)[:2]
            visible = max(self.moves(control), default=0.0) > MIN_VISIBLE_FRACTION
            self.set_to(control, *start)
            if other is not None:
                moved = f"{control_name(other)} = {control_value(other)}"
                self.set_to(other, *other_start)
                if visible:
                    self.notes.append(f"{name} shows only with {moved}")
                    self.helped.append((control_name(other), option))
            if visible:
                return
        pytest.fail(f"moving {name} never changes the plot visibly (by more than "
                    f"{MIN_VISIBLE_FRACTION:.0e} of its pixels), with or without other "
                    f"controls moved; last image: {keep_images(name, self.screenshot())}",
                    pytrace=False)

    @staticmethod
    def variations(others):
        """``(control, option)`` to try: every other option of each dropdown first
        (a road choice changes most), then each slider at an end (option None)."""
        for other in sorted(others, key=lambda c: not is_dropdown(c)):
            if is_dropdown(other):
                start = control_value(other)
                yield from ((other, o) for o in options(other) if o != start)
            else:
                yield other, None

    def nudge(self, control, option) -> None:
        """Select ``option`` of a dropdown, or move a slider to an end."""
        if is_dropdown(control):
            select = control.locator("select")
            self.change(control, lambda: select.select_option(option), "nudge", check=False)
            return
        if is_disabled(control):
            return
        handle = control.locator(".noUi-handle")
        if self.change(control, lambda: handle.press("End"), "nudge", check=False) is None:
            self.change(control, lambda: handle.press("Home"), "nudge", check=False)

    def exercise_all(self) -> int:
        """Exercise every slider and dropdown; return how many there are."""
        controls = self.explorer.all(".suspension-control")
        for control in controls:
            self.exercise(control, [c for c in controls if c is not control])
        return len(controls)


# --- what the student sees -------------------------------------------------------
SHARPNESS = 1.8  # backing pixels per displayed pixel, at least (device pixel ratio 2)


def sharpness(explorer) -> dict:
    """Pixels per displayed pixel of the background image and the moving-parts canvas."""
    return explorer.locator(".suspension-figure").evaluate(
        "f => ({image: f.querySelector('img').naturalWidth / f.querySelector('img').clientWidth,"
        " canvas: f.querySelector('canvas').width / f.querySelector('canvas').clientWidth})")


def truncated_labels(explorer) -> list[str]:
    """Texts of labels, value boxes and dropdowns cut short (scrollWidth > clientWidth;
    a dropdown's scrollWidth ignores its text: its chosen option's text is measured
    against the box less its padding and arrow)."""
    return explorer.evaluate(
        "e => { const ctx = document.createElement('canvas').getContext('2d');"
        " const cut = (x) => { if (x.tagName !== 'SELECT')"
        "   return x.scrollWidth > x.clientWidth + 1;"
        "  const s = getComputedStyle(x); ctx.font = s.font;"
        "  const room = x.clientWidth - parseFloat(s.paddingLeft) - parseFloat(s.paddingRight);"
        "  return ctx.measureText(x.options[x.selectedIndex].text).width > room; };"
        " return [...e.querySelectorAll('.suspension-label .widget-html-content, "
        ".suspension-readout input, .suspension-control select')]"
        ".filter(cut).map(x => x.tagName === 'SELECT' ? x.options[x.selectedIndex].text"
        " : (x.value || x.innerText)); }")


def static_picture(explorer) -> dict:
    """The explorer's output and the image output after it (its start picture for
    renderers without a kernel): is the explorer marked live, is the picture hidden?"""
    return explorer.evaluate(
        "e => { const child = e.closest('.jp-OutputArea-child');"
        " const next = child && child.nextElementSibling;"
        " const out = next && next.querySelector(':scope > .jp-OutputArea-output');"
        " return {live: !!child && child.classList.contains('suspension-live'),"
        " picture: !!out && out.dataset.mimeType === 'image/png',"
        " hidden: !!next && getComputedStyle(next).display === 'none'}; }")
