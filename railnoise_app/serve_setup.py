"""``panel serve --setup railnoise_app/serve_setup.py``: once per server process, before any session.

Loads and warms the app's modules, then freezes the import-time objects out of the garbage
collector and sets its serving thresholds (see :mod:`railnoise_app.serving`). With
``RAILNOISE_SESSION_POOL=N`` (``railnoise serve --pool N``) page requests for the plain app URL
are answered from N sessions built while the server is idle (:mod:`railnoise_app.session_pool`).
"""
from railnoise_app.serving import prepare_process
from railnoise_app.session_pool import install, pool_size_from_env

prepare_process()
install(pool_size_from_env())
