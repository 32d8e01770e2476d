"""The browser workbench (``stickslip serve``): a thin layer over the Python API.

:mod:`.forms` turns a motor file into form fields and back through the config loader;
:mod:`.compute` calls the library (simulate, load curve, FRF, noise, speed map) with bounded
inputs; :mod:`.jobs` keeps one session per browser tab and runs the computations in a thread
pool; :mod:`.app` is the FastAPI application serving the page (``static/``, plotly.js from the
``plotly`` package: no CDN) and its JSON API. See docs/workbench.md.
"""

from .app import create_app

__all__ = ["create_app"]
