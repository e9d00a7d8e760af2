"""A sphinx-gallery image scraper for the pyplot-free figures that vfoadr draws.

Every plotting function of vfoadr returns a plain :class:`matplotlib.figure.Figure` without
pyplot state (no global figure registry, nothing left open by a library call), so sphinx-gallery's
own ``"matplotlib"`` scraper, which reads ``pyplot.get_fignums()``, never sees them. This one
looks for ``Figure`` objects among a tutorial's global variables after each cell and embeds
each new one once; figures made with pyplot are left to the ``"matplotlib"`` scraper listed after
it. A figure is shown in the cell that first binds it to a global name.
"""

from __future__ import annotations

import weakref
from pathlib import PurePosixPath
from typing import Any

_SHOWN: weakref.WeakSet[Any] = weakref.WeakSet()


def figure_scraper(block: Any, block_vars: dict[str, Any], gallery_conf: dict[str, Any]) -> str:
    """Save the cell's new pyplot-free figures and return their reStructuredText.

    Parameters
    ----------
    block : sphinx_gallery.py_source_parser.Block
        The cell just executed (unused).
    block_vars : dict
        sphinx-gallery's block variables (``example_globals``, ``image_path_iterator``).
    gallery_conf : dict
        sphinx-gallery's configuration (``src_dir``).

    Returns
    -------
    str
        The images' reStructuredText, empty when the cell made no new figure.
    """
    from matplotlib.figure import Figure
    from sphinx_gallery.scrapers import figure_rst

    new = []
    for value in list(block_vars["example_globals"].values()):
        if isinstance(value, Figure) and value.canvas.manager is None and value not in _SHOWN:
            new.append(value)
            _SHOWN.add(value)
    paths = []
    for fig, image_path in zip(new, block_vars["image_path_iterator"], strict=False):
        path = PurePosixPath(image_path)
        fig.savefig(path, dpi=100)
        paths.append(path)
    return figure_rst(paths, gallery_conf["src_dir"]) if paths else ""
