"""Controls of the explorers: a full label with its unit, a slider, a typed value.

ipywidgets' own slider readout parses typed text with JavaScript's
``parseFloat``: "0,5" silently becomes 0 and is clamped to the minimum. Here the
slider has no readout; a text box next to it shows the value and reads what a
student types in Python (:func:`parse_number`): a decimal comma is understood,
anything else that is not a number is refused with a message, and a value
outside the range is set to the nearest end with a message saying so.
"""

from __future__ import annotations

import math
import re
import threading

import ipywidgets as widgets

from ._view import set_quietly

__all__ = ["slider", "parse_number", "Row", "unit_html"]

_UNITS = {"kg m^2": "kg m²", "m/s^2": "m/s²", "kg m2": "kg m²", "-": "–"}


def unit_html(unit: str) -> str:
    """A unit as typeset text: carets become superscripts (kg m^2 -> kg m²)."""
    return _UNITS.get(unit, unit.replace("^2", "²").replace("^3", "³"))


def slider(name: str, unit: str, min: float, max: float, step: float, value: float,
           fmt: str = ".3g", label: str | None = None) -> widgets.FloatSlider:
    """A float slider for ``name [unit]`` (``label``: the full wording shown, if
    longer than ``name``), updating while it is dragged; ``fmt`` formats its value."""
    slider = widgets.FloatSlider(value=value, min=min, max=max, step=step, readout=False,
                                 readout_format=fmt, continuous_update=True,
                                 layout=widgets.Layout(width="auto", flex="1 1 8em",
                                                       min_width="6em"))
    slider.description_allow_html = False
    slider._label = label or name
    slider._unit = unit
    return slider


def parse_number(text: str, *, integer: bool = False) -> tuple[float | None, str]:
    """``(value, note)`` for typed ``text``: value None if refused (note says why).

    Accepts "0.5", "0,5" (a decimal comma), "-1.2e3", "1 200" (a thousands
    space), and the typographic minus; refuses "1,200.5", "1.2.3", "abc", "nan".
    """
    raw = text.strip().replace("\u2212", "-").replace("\u2009", "").replace(" ", "")
    note = ""
    if "," in raw:
        if re.fullmatch(r"[-+]?\d*,\d+([eE][-+]?\d+)?", raw):
            raw = raw.replace(",", ".")
            note = "decimal comma read as a point"
        else:
            return None, f"cannot read {text.strip()!r} as a number (use a decimal point)"
    try:
        value = float(raw)
    except ValueError:
        return None, f"cannot read {text.strip()!r} as a number"
    if not math.isfinite(value):
        return None, f"{text.strip()!r} is not a finite number"
    if integer:
        if value != round(value):
            return None, f"{text.strip()!r} is not a whole number"
        value = int(round(value))
    return value, note


class Row:
    """One control's row: its label (wrapping, never cut), the control and a
    text box showing the value that also takes typed values."""

    def __init__(self, control, label: str, unit: str = "", fmt: str = ".3g",
                 notice: widgets.HTML | None = None, lock: threading.RLock | None = None):
        self.control, self.fmt, self.notice = control, fmt, notice
        # The explorer's lock: a typed value runs the explorer's update, which
        # must not run on two threads at once (see Explorer.update).
        self._lock = lock if lock is not None else threading.RLock()
        self.name = label
        self.unit = unit
        # The unit never wraps inside itself (wrap the wording, not the unit).
        unit_text = "–" if unit == "-" else unit_html(unit)
        text = (f"{label} <span class='suspension-unit'>[{unit_text}]</span>" if unit
                else label)
        self.label = widgets.HTML(value=text, layout=widgets.Layout(width="118px",
                                                                  min_width="118px"))
        self.label.add_class("suspension-label")
        if isinstance(control, widgets.Dropdown):
            # A choice needs no typed value; it takes the width of two columns.
            self.text = None
            control.layout = widgets.Layout(width="auto", flex="1 1 auto")
            items, span = [self.label, control], "span 2"
        else:
            self.text = widgets.Text(value=self.format(control.value), continuous_update=False,
                                     layout=widgets.Layout(width="56px", min_width="56px"))
            self.text.add_class("suspension-readout")
            self._showing = self.text.value
            self.text.observe(self._typed, names="value")
            control.observe(self._moved, names="value")
            items, span = [self.label, control, self.text], None
        self.box = widgets.HBox(items, layout=widgets.Layout(align_items="center",
                                                             width="100%", margin="0"))
        self.box.add_class("suspension-control")
        if span:
            # Two grid columns, by the explorer's style sheet (a Layout's grid_column
            # does not reach the page here).
            self.box.add_class("suspension-wide")
        self.widget = self.box

    # -- value <-> text --------------------------------------------------------
    def format(self, value) -> str:
        if isinstance(self.control, widgets.SelectionSlider):
            return str(self.control.label)
        if isinstance(self.control, widgets.IntSlider):
            return f"{int(value)}"
        return format(value, self.fmt).replace("-", "\u2212") if value < 0 else format(value, self.fmt)

    def show_value(self, quietly: bool = False) -> None:
        """Show the control's value in the value box; ``quietly``: without a
        message to the browser (the explorer's next frame carries it)."""
        if self.text is None:
            return
        self._showing = self.format(self.control.value)
        if quietly:
            set_quietly(self.text, "value", self._showing)
        else:
            self.text.value = self._showing

    def _moved(self, _change) -> None:
        with self._lock:
            self.show_value()

    def _say(self, note: str, refused: bool = False) -> None:
        if self.notice is not None:
            color = "#b00020" if refused else "#555"
            self.notice.value = (f"<span style='color:{color}'>{self.name}: {note}</span>"
                                 if note else "")

    def _typed(self, change) -> None:
        with self._lock:
            self._apply_typed(change["new"])

    def _apply_typed(self, text: str) -> None:
        if text == self._showing:
            return
        control = self.control
        if isinstance(control, widgets.SelectionSlider):
            labels = {str(o).strip().upper(): o for o in control.options}
            key = text.strip().upper()
            if key in labels:
                control.value = labels[key]
                self._say("")
            else:
                self._say(f"{text.strip()!r} refused: choose one of "
                          f"{', '.join(map(str, control.options))}", refused=True)
            self._showing = self.format(control.value)
            self.text.value = self._showing
            return
        value, note = parse_number(text, integer=isinstance(control, widgets.IntSlider))
        if value is None:
            self._say(f"{note}; kept {self.format(control.value)}", refused=True)
        else:
            if value < control.min or value > control.max:
                end = control.min if value < control.min else control.max
                note = (f"{self.format(value)} is outside {self.format(control.min)} to "
                        f"{self.format(control.max)}: set to {self.format(end)}")
                value = end
            self._say(note)
            control.value = value
        self._showing = self.format(control.value)
        self.text.value = self._showing

    # -- disabling -------------------------------------------------------------
    def disable(self, why: str | None) -> None:
        """Disable the control, ``why`` as its tooltip (None: enable it again); the
        explorer says why in its hint line."""
        off = why is not None
        self.control.disabled = off
        if self.text is not None:
            self.text.disabled = off
        self.label.tooltip = why or None
        if off:
            self.box.add_class("suspension-disabled")
        else:
            self.box.remove_class("suspension-disabled")
