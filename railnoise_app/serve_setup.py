"""``panel serve --setup railnoise_app/serve_setup.py``: once per server process, before any session.

Loads and warms the app's modules, then freezes the import-time objects out of the garbage
collector and sets its serving thresholds (see :mod:`railnoise_app.serving`).
"""
from railnoise_app.serving import prepare_process

prepare_process()
