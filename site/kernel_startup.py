"""IPython startup file for the site build's kernels (site/build.py installs it).

A matplotlib figure's plain-text form is normally ``<Figure size 640x480 with 2
Axes>``. Here it names what the figure shows, from its titles and axis labels,
so that the site can use it as the image's alt text (site/_ext/lesson_outputs.py).
Nothing else about the kernel or the lesson changes: everything is defined inside
one function that is deleted afterwards, so the lesson's namespace stays the one
a plain kernel gives.
"""


def _install_figure_text() -> None:
    import re
    import sys

    def plain(text: str) -> str:
        """Mathtext made readable: ``$\\zeta$`` -> ``zeta``, ``$M_b$`` -> ``M_b``."""
        text = re.sub(r"\\(mathrm|mathit|mathbf|operatorname|text)\s*", "", text)
        text = text.replace("$", "").replace("\\,", " ").replace("\\", "")
        return re.sub(r"\s+", " ", text.replace("{", "").replace("}", "")).strip()

    def axes_text(ax) -> str:
        """An axes' title with what it plots: ``title (y against x)``."""
        title = " ".join(t for t in (ax.get_title("left"), ax.get_title(),
                                     ax.get_title("right")) if t)
        labels = [label for label in (ax.get_ylabel(), ax.get_xlabel()) if label]
        if title and labels:
            return f"{title} ({' against '.join(labels)})"
        return title or " against ".join(labels)

    def figure_text(fig, printer, cycle) -> None:
        """``Figure: <suptitle>; <panel>; ...``."""
        parts = []
        suptitle = getattr(fig, "_suptitle", None)
        if suptitle is not None and suptitle.get_text():
            parts.append(suptitle.get_text())
        parts += [text for text in map(axes_text, fig.axes) if text]
        if parts:
            printer.text(plain("Figure: " + "; ".join(dict.fromkeys(parts))))
        else:
            printer.text(f"Figure: a drawing with {len(fig.axes)} panel(s) and no title")

    shell = get_ipython()  # noqa: F821 -- defined in IPython startup files
    formatter = shell.display_formatter.formatters["text/plain"]

    def register(*_) -> None:
        # Activating the inline backend (at the first pyplot import) removes every
        # formatter for Figure, so register again before each cell and before the
        # backend shows the cell's figures (its post_execute hook comes after this one).
        figure = sys.modules.get("matplotlib.figure")
        if figure is not None and formatter.type_printers.get(figure.Figure) is not figure_text:
            formatter.for_type(figure.Figure, figure_text)

    shell.events.register("pre_run_cell", register)
    shell.events.register("post_execute", register)


_install_figure_text()
del _install_figure_text
