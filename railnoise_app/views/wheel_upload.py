"""A wheel-section CSV from the browser: validated strictly, then selected in one step.

The file (columns ``r_m,z_m``, the format of ``data/wheel_sections/*.section.csv``) is parsed
by :func:`railnoise_app.physics.wheel_fe.parse_section_csv` (a ``# source:`` line, the header,
3–500 vertices, r > 0, a simple polygon that the last vertex closes to the first, at most
100 kB), then checked here for what the dashboard can afford and mesh: the estimated number of
quadratic triangles at the current element size (area / (√3/4 h²)) at most
:data:`MAX_TRIANGLES` (the FE and the BEM grow with it; the 920 mm preset has about 900), the
polygon meshed once (so a section the mesher refuses is refused now, not later on the FE), and
the contact offset on the new section's tread (:meth:`WheelFE.load_custom_section`). Any
problem raises ``ValueError`` naming the file and the problem; nothing changes then.
"""
from __future__ import annotations

import math

from ..models.wheel_fe import CUSTOM_SECTION, WheelFE
from ..physics import wheel_fe as fe

__all__ = ["MAX_SECTION_BYTES", "MAX_TRIANGLES", "estimated_triangles", "load_section_upload"]

#: Largest section file accepted, bytes (that of the parser).
MAX_SECTION_BYTES = 100_000
#: Largest estimated mesh of an uploaded section at the current element size [triangles].
MAX_TRIANGLES = 3000


def estimated_triangles(section: fe.WheelSection, element_size: float) -> int:
    """Triangles of side ``element_size`` (m) that fill the section's area: area / (√3/4 h²).

    Parameters
    ----------
    section : WheelSection
        The polygon.
    element_size : float
        Target element edge h in m.

    Returns
    -------
    int
    """
    return int(math.ceil(section.area / (math.sqrt(3.0) / 4.0 * float(element_size) ** 2)))


def load_section_upload(wheel_fe: WheelFE, data, filename: str) -> fe.WheelSection:
    """Validate an uploaded section CSV and select it on ``wheel_fe`` (``section = "custom"``).

    Parameters
    ----------
    wheel_fe : WheelFE
        The session's FE wheel; changed only if every check passes.
    data : bytes or str
        The file's content (UTF-8).
    filename : str
        The file's name (user text), named in every message.

    Returns
    -------
    WheelSection
        The polygon now selected.

    Raises
    ------
    ValueError
        ``"<filename>: <problem>"``; ``wheel_fe`` is unchanged.
    """
    name = filename or "section CSV"
    if data is None or len(data) == 0:
        raise ValueError(f"{name}: the file is empty")
    if len(data) > MAX_SECTION_BYTES:
        raise ValueError(f"{name}: the file is larger than {MAX_SECTION_BYTES // 1000} kB")
    try:
        section = fe.parse_section_csv(data, source=name, name=CUSTOM_SECTION)
    except fe.SectionError as exc:
        raise ValueError(str(exc)) from None
    h = float(wheel_fe.element_size)
    n = estimated_triangles(section, h)
    if n > MAX_TRIANGLES:
        raise ValueError(
            f"{name}: the section is too large to mesh here: about {n} triangles at "
            f"wheel_fe.element_size = {h * 1e3:g} mm (at most {MAX_TRIANGLES}; area "
            f"{section.area * 1e4:.4g} cm²); a railway wheel section is about 300 cm²")
    try:
        fe.mesh_section(section, h)
    except ValueError as exc:
        raise ValueError(f"{name}: cannot be meshed with wheel_fe.element_size = {h * 1e3:g} mm: "
                         f"{exc}") from None
    try:
        return wheel_fe.load_custom_section(data)
    except ValueError as exc:
        raise ValueError(f"{name}: {exc}") from None
