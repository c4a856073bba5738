"""Live figures of the Wheel page: the section with its FE mesh and the deformed section of a mode.

Built once per session with :mod:`.live`'s helpers, their sources refilled in place from the
:mod:`.wheel_data` dicts of the view (:class:`~.wheel.WheelView`). Both figures have the axial
coordinate z (from the web plane) on x and the radius r on y, in m, with equal aspect.
"""
from __future__ import annotations

import holoviews as hv
import numpy as np
from bokeh.models import ColorBar, ColumnDataSource, LinearColorMapper
from bokeh.palettes import Viridis256

from .live import PALETTE, LiveFigure, add_hover, add_line, new_figure, place_legend

__all__ = ["section_figure", "mode_shape_figure", "section_element", "mode_shape_element",
           "AXIAL_LABEL", "RADIUS_LABEL", "MAGNITUDE_LABEL"]

AXIAL_LABEL = "Axial position z from the web plane [m]"
RADIUS_LABEL = "Radius r [m]"
MAGNITUDE_LABEL = "|u| / max |u| [-]"
SECTION_TITLE = "FE wheel section and mesh"
MODE_TITLE = "Deformed section of a mode"


_Z = hv.Dimension("z", label="Axial position z from the web plane [m]")
_R = hv.Dimension("r", label="Radius r [m]")
_MAG = hv.Dimension("magnitude", label="|u| / max |u| [-]")


def _polys(xs) -> list:
    return [np.asarray(x, dtype=np.float32) for x in xs]


def _equal_aspect(fig) -> None:
    fig.match_aspect = True  # both ranges are DataRange1d (new_figure without x_range)
    fig.aspect_scale = 1.0


def section_figure(view) -> LiveFigure:
    """The section polygon, its quadratic triangles and the contact point (z, r in m).

    Parameters
    ----------
    view : WheelView
        Its ``section_data()`` (:func:`.wheel_data.section_mesh_data`) fills the figure.

    Returns
    -------
    LiveFigure
    """
    fig = new_figure(SECTION_TITLE, AXIAL_LABEL, RADIUS_LABEL, height=420)
    _equal_aspect(fig)
    mesh = ColumnDataSource({"xs": [], "ys": []})
    outline = ColumnDataSource({"z": [], "r": []})
    contact = ColumnDataSource({"z": [], "r": []})
    tris = fig.patches("xs", "ys", source=mesh, fill_color=PALETTE[0], fill_alpha=0.15,
                       line_color=PALETTE[0], line_width=0.6, legend_label="FE mesh (quadratic triangles)",
                       name="mesh")
    add_line(fig, outline, "z", "r", "Section polygon", 7, line_width=1.5)
    dot = fig.scatter("z", "r", source=contact, size=10, marker="triangle", color=PALETTE[3],
                      legend_label="Contact (rolling radius)", name="contact")
    add_hover(fig, [tris, dot], [("", "$name"), (AXIAL_LABEL, "$x{0.000}"), (RADIUS_LABEL, "$y{0.000}")],
              mode="mouse")
    place_legend(fig, "bottom_right")

    def update():
        d = view.section_data()
        mesh.data = {"xs": _polys(d["xs"]), "ys": _polys(d["ys"])}
        outline.data = {"z": d["outline_z"].astype(np.float32), "r": d["outline_r"].astype(np.float32)}
        contact.data = {"z": [d["contact_z"]], "r": [d["contact_r"]]}
    return LiveFigure(view, fig, update)


def mode_shape_figure(view) -> LiveFigure:
    """The undeformed mesh and the deformed section of ``view.mode`` at ``view.mode_scale``.

    The deformed triangles are coloured by |u|/max|u| (including the circumferential
    component, which does not move the drawing). The titles are fixed (they fit beside each
    other); the page says which mode is drawn and the mesh size.

    Parameters
    ----------
    view : WheelView
        Its ``mode_shape_data()`` (:func:`.wheel_data.mode_shape_data`) fills the figure; it
        follows ``revision``, ``mode`` and ``mode_scale``.

    Returns
    -------
    LiveFigure
    """
    fig = new_figure(MODE_TITLE, AXIAL_LABEL, RADIUS_LABEL, height=420)
    _equal_aspect(fig)
    rest = ColumnDataSource({"xs": [], "ys": []})
    moved = ColumnDataSource({"xs": [], "ys": [], "magnitude": []})
    # no legend: a colour-mapped glyph's legend entry fails in BokehJS while its source is empty
    # ("offset is outside the bounds of the DataView"); the page says what grey and colour are
    fig.patches("xs", "ys", source=rest, fill_alpha=0.0, line_color="gray", line_alpha=0.5,
                line_width=0.5, name="undeformed")
    cmap = LinearColorMapper(palette=Viridis256, low=0.0, high=1.0)
    tris = fig.patches("xs", "ys", source=moved, fill_color={"field": "magnitude", "transform": cmap},
                       fill_alpha=0.85, line_color="black", line_alpha=0.3, line_width=0.3,
                       name="deformed")
    fig.add_layout(ColorBar(color_mapper=cmap, title=MAGNITUDE_LABEL, width=10), "right")
    add_hover(fig, [tris], [(MAGNITUDE_LABEL, "@magnitude{0.00}"), (AXIAL_LABEL, "$x{0.000}"),
                            (RADIUS_LABEL, "$y{0.000}")], mode="mouse")

    def update():
        d = view.mode_shape_data()
        rest.data = {"xs": _polys(d["xs"]), "ys": _polys(d["ys"])}
        moved.data = {"xs": _polys(d["deformed_xs"]), "ys": _polys(d["deformed_ys"]),
                      "magnitude": np.asarray(d["magnitude"], dtype=np.float32)}
    return LiveFigure(view, fig, update, depends=("revision", "mode", "mode_scale"))


# -- HoloViews elements (notebooks), from the same data ---------------------------------------
def section_element(data: dict) -> hv.Overlay:
    """The section's FE mesh, outline and contact as HoloViews elements (z, r in m, equal aspect).

    Parameters
    ----------
    data : dict
        :func:`.wheel_data.section_mesh_data`.

    Returns
    -------
    hv.Overlay
    """
    mesh = hv.Polygons([{"z": x, "r": y} for x, y in zip(data["xs"], data["ys"])], kdims=[_Z, _R],
                       label="FE mesh").opts(fill_alpha=0.15, line_width=0.5, data_aspect=1)
    outline = hv.Curve((data["outline_z"], data["outline_r"]), _Z, _R, label="Section polygon")
    contact = hv.Scatter(([data["contact_z"]], [data["contact_r"]]), _Z, _R,
                         label="Contact").opts(size=10, marker="triangle")
    return (mesh * outline * contact).opts(title=SECTION_TITLE)


def mode_shape_element(data: dict) -> hv.Overlay:
    """Undeformed (grey) and deformed section of a mode, coloured by |u|/max|u|.

    Parameters
    ----------
    data : dict
        :func:`.wheel_data.mode_shape_data`.

    Returns
    -------
    hv.Overlay
    """
    rest = hv.Polygons([{"z": x, "r": y} for x, y in zip(data["xs"], data["ys"])],
                       kdims=[_Z, _R]).opts(fill_alpha=0.0, line_color="gray", line_width=0.5)
    moved = hv.Polygons([{"z": x, "r": y, "magnitude": float(c)} for x, y, c in
                         zip(data["deformed_xs"], data["deformed_ys"], data["magnitude"])],
                        kdims=[_Z, _R], vdims=[_MAG]).opts(color="magnitude", cmap="viridis",
                                                           colorbar=True, clim=(0, 1), line_width=0.3)
    return (rest * moved).opts(title=f"{MODE_TITLE}: {data['label']}", data_aspect=1)
