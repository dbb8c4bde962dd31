"""The look of the workbook's flat (matplotlib) plots, and what each plot shows in words.

Every 2D plot of the workbook (the t(l) lines of notebook 02, the precision study of
notebook 06, the dot product's shadow of notebook 00) draws its lines with
:data:`LINE_LOOKS`: the Okabe–Ito colours, and a different dash pattern and marker for
each line, so that two lines stay apart in grey print and under every common
colour-vision deficiency (under protanopia blue and vermillion differ in lightness, and
solid and dashed differ in any case).

:func:`describe_plot` says in one or two sentences what a figure shows (its titles, axes,
legend entries and how each line is drawn): the alternative text that a screen reader
reads for the picture in a notebook and on the course page (``course.export``).
:func:`use_plot_style` makes both the default of a kernel: the colours and dashes for
lines drawn without a style of their own, and the description stored with every plot
the notebook shows (``metadata["image/png"]["alt"]`` of the output).

A room of its own below :mod:`course.figures` and :mod:`course.precision`, so that a plot
needs neither PyVista nor VTK. matplotlib is imported only when a plot is made.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

__all__ = ["OKABE_ITO", "LineLook", "LINE_LOOKS", "line_look", "use_plot_style",
           "describe_plot", "DESCRIPTION_KEY"]

#: The Okabe–Ito palette by name (Okabe & Ito, "Color Universal Design", 2008): the
#: colours of :class:`course.figures.Palette`, readable with every common colour-vision
#: deficiency.
OKABE_ITO: dict[str, str] = {
    "blue": "#0072B2",
    "vermillion": "#D55E00",
    "bluish green": "#009E73",
    "reddish purple": "#CC79A7",
    "orange": "#E69F00",
    "sky blue": "#56B4E9",
    "black": "#000000",
    "yellow": "#F0E442",
}

#: Where a notebook output keeps the description of its picture (nbformat output
#: metadata, keyed by MIME type): ``output.metadata["image/png"]["alt"]``.
DESCRIPTION_KEY = "alt"


@dataclass(frozen=True)
class LineLook:
    """How one line of a plot is drawn: colour, dash pattern and marker, with their names.

    The names are what :func:`describe_plot` says ("α = 60°, vermillion, dashed, squares").
    """

    color: str
    linestyle: str | tuple
    marker: str
    color_name: str
    linestyle_name: str
    marker_name: str

    def kwargs(self) -> dict[str, Any]:
        """Keyword arguments for ``axes.plot``: ``axes.plot(x, y, **look.kwargs())``."""
        return {"color": self.color, "linestyle": self.linestyle, "marker": self.marker}


#: The lines of a plot in the order they are drawn. No two share a colour, a dash pattern
#: or a marker; the first four stay apart under protanopia, deuteranopia and tritanopia
#: (blue and vermillion, the first two, differ most in lightness).
LINE_LOOKS: tuple[LineLook, ...] = (
    LineLook(OKABE_ITO["blue"], "-", "o", "blue", "solid", "circles"),
    LineLook(OKABE_ITO["vermillion"], "--", "s", "vermillion", "dashed", "squares"),
    LineLook(OKABE_ITO["bluish green"], "-.", "^", "bluish green", "dash-dotted", "triangles"),
    LineLook(OKABE_ITO["reddish purple"], ":", "D", "reddish purple", "dotted", "diamonds"),
    LineLook(OKABE_ITO["orange"], (0, (6, 2, 1, 2, 1, 2)), "v", "orange", "dash-dot-dotted",
             "down triangles"),
    LineLook(OKABE_ITO["black"], (0, (10, 3)), "x", "black", "long-dashed", "crosses"),
)


def line_look(index: int) -> LineLook:
    """The look of the line number ``index`` (0, 1, 2, …) of a plot; repeats after six.

    Examples
    --------
    >>> first, second = line_look(0), line_look(1)
    >>> first.color != second.color and first.linestyle != second.linestyle
    True
    """
    if isinstance(index, bool) or not isinstance(index, int):
        raise TypeError(f"index must be a whole number (the line's number), not {index!r}")
    if index < 0:
        raise ValueError(f"index must be 0 or more (the line's number), not {index}")
    return LINE_LOOKS[index % len(LINE_LOOKS)]


def _look_names(line) -> str:
    """How a drawn line looks, in words: "vermillion, dashed, squares"."""
    from matplotlib.colors import to_hex

    colour = to_hex(line.get_color()).upper()
    names = [name for name, value in OKABE_ITO.items() if value == colour]
    style = line.get_linestyle()
    style_names = {"-": "solid", "--": "dashed", "-.": "dash-dotted", ":": "dotted"}
    words = names[:1]
    if style in ("None", "none", " ", ""):
        words.append("points only")
    else:
        words.append(style_names.get(style, "patterned"))
    marker = line.get_marker()
    marker_names = {look.marker: look.marker_name for look in LINE_LOOKS}
    if marker not in (None, "None", "none", "", " ") and marker in marker_names:
        words.append(marker_names[marker])
    return ", ".join(words)


def _legend_texts(axes) -> list[str]:
    legend = axes.get_legend()
    if legend is None:
        return []
    return [text.get_text() for text in legend.get_texts() if text.get_text()]


def _describe_axes(axes) -> str:
    title = axes.get_title() or axes.get_title("left") or axes.get_title("right")
    parts = []
    if title:
        parts.append(f"“{title}”")
    xlabel, ylabel = axes.get_xlabel(), axes.get_ylabel()
    if xlabel and ylabel:
        parts.append(f"{ylabel} against {xlabel}")
    elif xlabel or ylabel:
        parts.append(f"along {xlabel or ylabel}")
    lines = [line for line in axes.get_lines() if not line.get_label().startswith("_")]
    if lines:
        parts.append("lines: " + "; ".join(f"{line.get_label()} ({_look_names(line)})"
                                          for line in lines))
    else:
        texts = _legend_texts(axes)
        if texts:
            parts.append("showing " + ", ".join(texts))
    if axes.images:
        parts.append("an image" if len(axes.images) == 1 else f"{len(axes.images)} images")
    return ": ".join(parts[:2]) + ("; " + "; ".join(parts[2:]) if len(parts) > 2 else "")


def describe_plot(figure) -> str:
    """What a matplotlib figure shows, in words: its titles, axes, lines and legends.

    The description for a screen reader, made from what the plot itself says: per panel
    its title, what is plotted against what, and each labelled line with its colour,
    dash pattern and marker; a colour bar's label; a legend of the whole figure.

    Parameters
    ----------
    figure : matplotlib.figure.Figure

    Returns
    -------
    str
        One paragraph, e.g. "A plot: “t(l)”: t against l; lines: α = 0° (blue, solid,
        circles); α = 90° (vermillion, dashed, squares)."

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> figure, axes = plt.subplots()
    >>> _ = axes.plot([0, 1], [0, 1], **line_look(1).kwargs(), label="α = 60°")
    >>> _ = axes.set(title="t(l)", xlabel="l", ylabel="t")
    >>> describe_plot(figure)
    'A plot: “t(l)”: t against l; lines: α = 60° (vermillion, dashed, squares).'
    >>> plt.close(figure)
    """
    panels = [axes for axes in figure.axes if axes.get_label() != "<colorbar>"]
    colour_bars = [axes for axes in figure.axes if axes.get_label() == "<colorbar>"]
    described = [_describe_axes(axes) for axes in panels]
    if len(panels) == 1:
        text = "A plot: " + described[0]
    else:
        sides = (["Left", "right"] if len(panels) == 2
                 else [f"panel {number}" for number in range(1, len(panels) + 1)])
        text = (f"{len(panels)} plots side by side. "
                + ". ".join(f"{side[0].upper()}{side[1:]}: {part}"
                            for side, part in zip(sides, described)))
    bar_labels = [bar.get_ylabel() or bar.get_xlabel() for bar in colour_bars]
    bar_labels = [label for label in bar_labels if label]
    if bar_labels:
        text += ". Colour scale: " + ", ".join(bar_labels)
    figure_legends = [text_item.get_text() for legend in figure.legends
                      for text_item in legend.get_texts() if text_item.get_text()]
    if figure_legends:
        text += ". Legend: " + ", ".join(figure_legends)
    suptitle = getattr(figure, "_suptitle", None)
    if suptitle is not None and suptitle.get_text():
        text = f"{suptitle.get_text()}. {text}"
    return text.rstrip(". ") + "."


def _describe_for_display(figure, include=None, exclude=None):
    """A mime-bundle formatter: no data of its own, the description as the PNG's metadata."""
    return {}, {"image/png": {DESCRIPTION_KEY: describe_plot(figure)}}


def use_plot_style() -> None:
    """Make the workbook's plot look and plot descriptions the default in this process.

    Lines drawn without a colour or dash pattern of their own cycle through
    :data:`LINE_LOOKS` (colour and dash; markers only where a plot asks for them). In a
    Jupyter kernel every matplotlib figure shown also stores its :func:`describe_plot`
    with the picture, which the course page uses as the image's alternative text.
    Called by ``import course.figures``; calling it again changes nothing.
    """
    import matplotlib as mpl
    from cycler import cycler

    mpl.rcParams["axes.prop_cycle"] = cycler(
        color=[look.color for look in LINE_LOOKS],
        linestyle=[look.linestyle for look in LINE_LOOKS])
    try:
        from IPython import get_ipython
    except ImportError:
        return
    shell = get_ipython()
    if shell is None or not hasattr(shell, "display_formatter"):
        return
    shell.display_formatter.mimebundle_formatter.for_type_by_name(
        "matplotlib.figure", "Figure", _describe_for_display)
