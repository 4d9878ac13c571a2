"""The package's figure style: text sizes that print at 8 pt or more, applied on request."""
from __future__ import annotations

import matplotlib.pyplot as plt
from matplotlib.text import Text

#: A figure is read printed at most this wide (in: a page's text width), where its smallest
#: text must still be ``MIN_PRINT_PT``; a narrower figure prints at its own size.
#: :func:`dexlib.figures.save` refuses a figure that breaks the rule.
PRINT_WIDTH_IN = 7.0
MIN_PRINT_PT = 8.0
#: The package's text sizes (pt), set by :func:`apply_style`: figures are drawn at print
#: width with these.
STYLE = {"font.size": 8.0, "axes.titlesize": 8.5, "axes.labelsize": 8.0, "xtick.labelsize": 8.0,
         "ytick.labelsize": 8.0, "legend.fontsize": 8.0, "figure.titlesize": 9.0}


def print_text_sizes(fig) -> list[tuple[float, str]]:
    """Every visible, non-empty text of ``fig`` with its size (pt) when the figure (its saved,
    tight extent) is printed :data:`PRINT_WIDTH_IN` wide, or at its own width if narrower;
    smallest first.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.

    Returns
    -------
    list of (float, str)
        (printed size in pt, text), smallest first.
    """
    fig.canvas.draw()
    width = fig.get_tightbbox(fig.canvas.get_renderer()).width       # inches
    scale = min(1.0, PRINT_WIDTH_IN / width)
    hidden = {id(t) for ax in fig.axes if not ax.axison
              for axis in (ax.xaxis, ax.yaxis) for t in axis.get_ticklabels(which="both")}
    out = [(t.get_fontsize() * scale, t.get_text()) for t in fig.findobj(Text)
           if t.get_visible() and t.get_text().strip() and id(t) not in hidden]
    return sorted(out)


def check_print_size(fig, stem: str = "figure") -> None:
    """Raise ``ValueError`` when some text of ``fig`` prints below :data:`MIN_PRINT_PT`
    (:func:`print_text_sizes`), naming the text and its size.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure, as it will be saved.
    stem : str
        Its name, for the message.
    """
    small = [(pt, txt) for pt, txt in print_text_sizes(fig) if pt < MIN_PRINT_PT - 1e-9]
    if small:
        pt, txt = small[0]
        raise ValueError(f"{stem}: {len(small)} text(s) print below {MIN_PRINT_PT:g} pt at "
                         f"{PRINT_WIDTH_IN:g} in wide, the smallest {txt!r} at {pt:.1f} pt; draw it narrower "
                         f"or its text larger")


def apply_style() -> None:
    """Set matplotlib's text sizes to :data:`STYLE` (the figures are drawn with them)."""
    plt.rcParams.update(STYLE)
