"""Helpers for the notebooks in ``notebooks/``.

``running_as_notebook`` is True in a Jupyter session and False when the notebooks run under
pytest (``tests/test_notebooks.py`` sets ``DRAKE_NAV_NOTEBOOK_TEST=1``) or as a plain script:
the notebooks then use short horizons, no real-time pacing, and never wait for a browser, a
slider or a button (the switch Drake's and manipulation's notebooks use).
"""

import os

__all__ = ["running_as_notebook"]


def _in_jupyter() -> bool:
    try:
        from IPython import get_ipython
    except ImportError:
        return False
    shell = get_ipython()
    return shell is not None and shell.__class__.__name__ == "ZMQInteractiveShell"


running_as_notebook: bool = _in_jupyter() and os.environ.get("DRAKE_NAV_NOTEBOOK_TEST") != "1"
