"""The dashboard's pages: each view with the controls that drive it.

A :class:`Page` is a ``pn.viewable.Viewer`` over one :class:`~railnoise_app.models.scenario.Scenario`:
``controls()`` (shown in the sidebar while the page is chosen: one navigation), ``__panel__()``
(its figures and messages) and ``dispose()``. Both are built the first time they are asked for,
so a new session builds only the page it shows. Pages hold no physics: they bind widgets to the
scenario's model objects and figures to the views' results (:mod:`..live`). Every message that can
quote user text is a :func:`..text.text_alert` (text only, never markup). One module per page.
"""
from .base import CUSTOM_PRESET, UI_MODELS, Page, warnings_alert
from .files import FilesPanel
from .interaction import InteractionPage
from .listen import ListenPage
from .noise import NoisePage
from .passby import PassbyPage
from .study import StudyPage
from .track import TrackPage
from .wheel import WheelPage

__all__ = ["Page", "TrackPage", "InteractionPage", "NoisePage", "StudyPage", "WheelPage", "PassbyPage",
           "ListenPage", "FilesPanel", "CUSTOM_PRESET", "UI_MODELS", "warnings_alert"]
