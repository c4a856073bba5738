"""Axisymmetric finite-element wheel: modes from the cross-section, receptance at the contact.

The wheel is a solid of revolution; its cross-section in (r, z) is a polygon (``r`` the
radius, ``z`` the axial coordinate, ``z = 0`` the web plane by convention, ``+z`` towards the
field side). For circumferential order n the displacement is (Fourier separation, e.g. Zienkiewicz
& Taylor, *The Finite Element Method*, Vol. 1, "axisymmetric solids under non-symmetric load")::

    u_r = U_r(r, z) cos nθ,   u_θ = U_θ(r, z) sin nθ,   u_z = U_z(r, z) cos nθ

(the rotated "sin partner" u_r = U_r sin nθ, u_θ = −U_θ cos nθ, u_z = U_z sin nθ has the same
frequencies, so one 2-D problem per n is solved). Strains (engineering shear)::

    ε_rr = ∂U_r/∂r,  ε_θθ = (U_r + n U_θ)/r,  ε_zz = ∂U_z/∂z,  γ_rz = ∂U_r/∂z + ∂U_z/∂r,
    γ_rθ = (−n U_r − U_θ)/r + ∂U_θ/∂r,  γ_θz = −n U_z/r + ∂U_θ/∂z

integrated with the weight 2πr (n = 0) or πr (n ≥ 1). At n = 0 the same formulas hold with
U_θ the torsional amplitude (u_θ = U_θ, the "cos 0" set), so the n = 0 problem holds both the
axisymmetric (U_r, U_z) modes and the torsional (U_θ) ones. With B = B₀ + n B₁ the stiffness is
K(n) = w_n [K₀₀ + n (K₀₁ + K₀₁ᵀ) + n² K₁₁]; the three matrices are assembled once.

Discretisation
--------------
Six-node (quadratic) triangles, 3 dof per node (U_r, U_θ, U_z), 7-point (degree 5) Gauss rule,
consistent mass; vectorised assembly over elements into SciPy sparse matrices. The mesh comes
from the section polygon (:func:`mesh_section`): boundary points every ≤ h along each edge, a
triangular lattice of spacing h inside (points closer than 0.55 h to the boundary dropped so the
Delaunay triangulation conforms to the edges), ``scipy.spatial.Delaunay``, triangles whose
centroid is outside removed, a few Laplacian smoothing passes, mid-edge nodes added. The mesh is
checked: every boundary segment is an element edge and the element areas add up to the
polygon's area (else :class:`MeshError`).

Eigen-solution: ``scipy.sparse.linalg.eigsh`` in shift-invert mode about σ = −(2π·10 Hz)²
(slightly below 0, so K − σM is positive definite even for a free body), one sparse LU per n,
the number of requested modes doubled until the largest found exceeds f_max. Boundary
``hub_clamped`` fixes every dof on the bore (the nodes at the smallest radius); ``free`` fixes
nothing (rigid-body modes: n = 0 axial translation and rotation about the axis, n = 1 lateral
translation and tilt — six zero frequencies counting the n = 1 sin partners).

Mode families (documented rules, :func:`classify_mode`)
--------------------------------------------------------
The kinetic energy of a mode is split into its radial, circumferential and axial parts
(e_r + e_θ + e_z = 1, exact with the consistent mass). Family: ``axial`` if e_z is the largest,
``radial`` if e_r is, ``circumferential`` if e_θ is. Nodal circles: the mode's dominant
component is averaged (mass-weighted) over the nodes of radial bands of width ≈ h from the bore
to the tread; sign changes of that profile between bands whose value exceeds 10 % of its
largest magnitude are the nodal circles (a clamped hub is a node, not a circle).

Contact and receptance
----------------------
The contact is on the tread at the axial position ``contact_z`` (from the web plane), at the
outermost point of the section there (the rolling radius), at θ = 0, which is taken at the
bottom of the wheel: the radial direction is then vertical (positive downwards, outwards) and
the axial one lateral (+z). Mode shapes are mass-normalised (∫ρ|u|²dV = 1 over the whole
wheel, including the cos nθ factor). At θ = 0 only the cos partner moves radially and axially
and only the sin partner (and the n = 0 torsion) moves circumferentially, so::

    α_ij(ω) = Σ_k φ_k,i φ_k,j / (ω_k² (1 + iη_k) − ω²),   η_k = 2ζ_k,   i, j ∈ {r, θ, z}

with φ_k = (U_r, 0, U_z) (cos partner) and (0, −U_θ, 0) (sin partner) for n ≥ 1 and
(U_r, U_θ, U_z) for n = 0. Modal mass at the contact in direction e: m_k = 1/φ_k,e².
Damping (assumption, as physics.md §5a / the shipped modal table): ζ = 1e-3 for n = 0,
1e-2 for n = 1 (these couple to the axle), 1e-4 for n ≥ 2 (a bare wheel).

Export
------
:func:`modal_table_text` writes the modes in the strict format of
:mod:`railnoise_app.physics.wheel_modal` (vertical modal mass at the contact), so the modal
noise path uses them unchanged.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import LinearOperator, eigsh, splu
from scipy.spatial import Delaunay

from ..caches import BoundedCache, register
from ..datafiles import data_files, data_root
from .textinput import checked_text

__all__ = [
    "MeshError",
    "SectionError",
    "WheelSection",
    "Material",
    "SectionMesh",
    "FEModes",
    "SECTION_FOLDER",
    "BOUNDARIES",
    "FAMILIES",
    "available_sections",
    "parse_section_csv",
    "load_section",
    "mesh_section",
    "assemble",
    "solve_modes",
    "wheel_fe_modes",
    "with_contact",
    "exported_mode_indices",
    "classify_mode",
    "contact_receptance",
    "default_damping",
    "kirchhoff_plate_frequency",
    "modal_table_text",
    "section_boundary_elements",
    "mode_normal_velocity",
    "mode_radiation_efficiency",
    "BORE_MODELS",
]

#: Data folder of the section polygons (``data/<SECTION_FOLDER>/*.section.csv``).
SECTION_FOLDER = "wheel_sections"
BOUNDARIES = ("hub_clamped", "free")
FAMILIES = ("axial", "radial", "circumferential")
_SIGMA_HZ = 10.0
_MAX_BYTES = 100_000
_MAX_VERTICES = 500


class MeshError(ValueError):
    """The section cannot be meshed (self-intersecting, too coarse an element size …)."""


class SectionError(ValueError):
    """Invalid section file; the message names the source and the line."""


def _ro(a, dtype=float):
    a = np.array(a, dtype=dtype)
    a.setflags(write=False)
    return a


# --------------------------------------------------------------------------------------------
# section polygon
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class WheelSection:
    """A wheel cross-section: a simple polygon in (r, z), r > 0, counter-clockwise.

    Attributes
    ----------
    r, z : ndarray
        Vertex coordinates in m (not closed: the last vertex connects to the first).
    name : str
        Preset name or ``"custom"``.
    source : tuple of str
        The ``# source:`` lines of the file.
    """

    r: np.ndarray
    z: np.ndarray
    name: str = "custom"
    source: tuple = ()

    def __post_init__(self):
        r = np.asarray(self.r, dtype=float).ravel()
        z = np.asarray(self.z, dtype=float).ravel()
        if r.size != z.size or r.size < 3:
            raise SectionError(f"section {self.name}: needs at least 3 vertices with r and z")
        if not (np.all(np.isfinite(r)) and np.all(np.isfinite(z))):
            raise SectionError(f"section {self.name}: coordinates must be finite")
        if np.any(r <= 0):
            raise SectionError(f"section {self.name}: every r must be > 0 (the section may not touch the axis)")
        if _signed_area(r, z) < 0:  # make it counter-clockwise in (r, z)
            r, z = r[::-1], z[::-1]
        seg = np.hypot(np.diff(np.r_[r, r[0]]), np.diff(np.r_[z, z[0]]))
        if np.any(seg <= 1e-9 * max(np.ptp(r), np.ptp(z))):
            raise SectionError(f"section {self.name}: repeated (coincident) vertices")
        if _self_intersects(r, z):
            raise SectionError(f"section {self.name}: the polygon intersects itself")
        object.__setattr__(self, "r", _ro(r))
        object.__setattr__(self, "z", _ro(z))

    @property
    def area(self) -> float:
        """Section area in m²."""
        return _signed_area(self.r, self.z)

    @property
    def volume(self) -> float:
        """Volume of revolution 2π ∫ r dA in m³ (exact for the polygon)."""
        r, z = self.r, self.z
        r1, z1 = np.roll(r, -1), np.roll(z, -1)
        cross = r * z1 - r1 * z
        # ∫ r dA = (1/6) Σ (r_i + r_{i+1}) (r_i z_{i+1} − r_{i+1} z_i)
        return float(2.0 * np.pi * np.sum((r + r1) * cross) / 6.0)

    def key(self) -> tuple:
        """Hashable identity of the geometry (for caches)."""
        return (tuple(np.round(self.r, 12)), tuple(np.round(self.z, 12)))

    def width_at(self, radius: float) -> float:
        """Total axial length of the section cut at ``radius`` (m).

        Parameters
        ----------
        radius : float
            Radius of the cut in m.

        Returns
        -------
        float
        """
        zs = _cut(self.r, self.z, radius, axis=0)
        return float(np.sum(zs[1::2] - zs[0::2])) if zs.size >= 2 else 0.0

    def outer_radius_at(self, z: float) -> float:
        """Outermost radius of the section on the line at axial position ``z`` (m).

        Parameters
        ----------
        z : float
            Axial position in m.

        Returns
        -------
        float

        Raises
        ------
        ValueError
            If the line misses the section.
        """
        rs = _cut(self.r, self.z, z, axis=1)
        if rs.size == 0:
            raise ValueError(f"the axial position z = {z:g} m is outside the section "
                             f"({self.z.min():g} … {self.z.max():g} m)")
        return float(rs.max())

    def parts(self) -> tuple[float, float]:
        """Radii (hub outer, rim inner) bounding the web, m.

        The web is the contiguous band of radii, through the thinnest cut of the lower 75 % of
        the radial span (not the flange), where the section's axial width is at most 1.5 × that
        width (a plate: the whole section). Remembered by geometry (:meth:`key`): 399 cuts take
        ~16 ms, and every check of a wheel configuration asks for them.

        Returns
        -------
        tuple of float
        """
        key = self.key()
        hit = _PARTS.get(key)
        if hit is None:
            hit = self._find_parts()
            _PARTS.put(key, hit)
        return hit

    def _find_parts(self) -> tuple[float, float]:
        """:meth:`parts` computed (not remembered)."""
        rr = np.linspace(self.r.min(), self.r.max(), 401)[1:-1]
        w = np.array([self.width_at(x) for x in rr])
        # the thinnest cut in the lower 75 % of the radial span (not the flange tip)
        low = rr <= self.r.min() + 0.75 * np.ptp(self.r)
        i0 = int(np.argmin(np.where(low, w, np.inf)))
        thin = w <= 1.5 * w[i0]
        lo = i0
        while lo > 0 and thin[lo - 1]:
            lo -= 1
        hi = i0
        while hi < rr.size - 1 and thin[hi + 1]:
            hi += 1
        hub = self.r.min() if lo == 0 else rr[lo]
        rim = self.r.max() if hi == rr.size - 1 else rr[hi]
        return float(hub), float(rim)


#: :meth:`WheelSection.parts` by geometry key (a few sections per process: presets, uploads)
_PARTS = BoundedCache("physics.wheel_fe.section_parts", max_entries=64)


def _signed_area(r, z) -> float:
    return float(0.5 * np.sum(r * np.roll(z, -1) - np.roll(r, -1) * z))


def _cut(r, z, value, axis):
    """Sorted crossings of the polygon with the line coordinate[axis] = value."""
    a, b = (r, z) if axis == 0 else (z, r)
    a1, b1 = np.roll(a, -1), np.roll(b, -1)
    v = value + 1e-12 * (1.0 + abs(value))  # avoid hitting vertices exactly
    m = (a - v) * (a1 - v) < 0
    t = (v - a[m]) / (a1[m] - a[m])
    return np.sort(b[m] + t * (b1[m] - b[m]))


def _self_intersects(r, z) -> bool:
    p = np.c_[r, z]
    q = np.roll(p, -1, axis=0)
    n = len(p)
    for i in range(n):
        a, b = p[i], q[i]
        j = np.arange(i + 2, n) if i > 0 else np.arange(2, n - 1)
        if j.size == 0:
            continue
        c, d = p[j], q[j]

        def orient(u, v, w):
            return np.sign((v[..., 0] - u[..., 0]) * (w[..., 1] - u[..., 1])
                           - (v[..., 1] - u[..., 1]) * (w[..., 0] - u[..., 0]))
        o1 = orient(a, b, c)
        o2 = orient(a, b, d)
        o3 = orient(c, d, a[None, :])
        o4 = orient(c, d, b[None, :])
        if np.any((o1 * o2 < 0) & (o3 * o4 < 0)):
            return True
    return False


def available_sections() -> list[str]:
    """Preset names of the shipped sections (``data/wheel_sections/<name>.section.csv``)."""
    return [p.name[: -len(".section.csv")] for p in data_files(SECTION_FOLDER, "*.section.csv")]


def parse_section_csv(text: str | bytes, *, source: str = "section CSV", name: str = "custom") -> WheelSection:
    """Parse a section polygon file (strict).

    Format: ``#`` lines (at least one ``# source: ...``; other comments free), the header
    row ``r_m,z_m`` and one vertex per row in m, in order around the section (either sense;
    not closed). ``z = 0`` is the web plane, ``+z`` the field side.

    Parameters
    ----------
    text : str or bytes
        CSV text (UTF-8).
    source : str
        Name used in error messages.
    name : str
        Name stored in the result.

    Returns
    -------
    WheelSection

    Raises
    ------
    SectionError
        On any format or value error, naming ``source`` and the line.
    """
    text = checked_text(text, source=source, max_bytes=_MAX_BYTES, error=SectionError, what="file")
    sources, header, rows = [], False, []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            key, _, rest = line[1:].strip().partition(":")
            if key.strip().lower() == "source":
                if header:
                    raise SectionError(f"{source}: line {lineno}: '# source:' must come before the header row")
                if not rest.strip():
                    raise SectionError(f"{source}: line {lineno}: empty '# source:' line")
                sources.append(rest.strip())
            continue
        cells = [c.strip() for c in line.split(",")]
        if not header:
            if tuple(c.lower() for c in cells) != ("r_m", "z_m"):
                raise SectionError(f"{source}: line {lineno}: expected the header row 'r_m,z_m', got {line[:80]!r}")
            header = True
            continue
        if len(cells) != 2:
            raise SectionError(f"{source}: line {lineno}: expected 2 values r_m,z_m, got {len(cells)}")
        try:
            r, z = float(cells[0]), float(cells[1])
        except ValueError:
            raise SectionError(f"{source}: line {lineno}: {line[:60]!r} is not two numbers") from None
        if not (math.isfinite(r) and math.isfinite(z)):
            raise SectionError(f"{source}: line {lineno}: coordinates must be finite")
        if not (0.0 < r <= 5.0 and abs(z) <= 5.0):
            raise SectionError(f"{source}: line {lineno}: r_m must be in (0, 5] m and |z_m| <= 5 m, got {r:g}, {z:g}")
        rows.append((r, z, lineno))
        if len(rows) > _MAX_VERTICES:
            raise SectionError(f"{source}: line {lineno}: more than {_MAX_VERTICES} vertices")
    if not sources:
        raise SectionError(f"{source}: no '# source:' line (name where the dimensions come from)")
    if not header:
        raise SectionError(f"{source}: no header row 'r_m,z_m'")
    if len(rows) < 3:
        raise SectionError(f"{source}: fewer than 3 vertices")
    arr = np.array([(r, z) for r, z, _ in rows])
    try:
        return WheelSection(arr[:, 0], arr[:, 1], name=name, source=tuple(sources))
    except SectionError as exc:
        raise SectionError(f"{source}: {exc}") from None


def load_section(name_or_path) -> WheelSection:
    """Load a section by preset name (``data/wheel_sections/<name>.section.csv``) or path.

    Parameters
    ----------
    name_or_path : str or Path
        Preset name such as ``"wheel_920mm"`` or a path to a ``.csv`` file.

    Returns
    -------
    WheelSection
    """
    p = Path(name_or_path)
    if p.suffix.lower() != ".csv" or not p.exists():
        p = data_root() / SECTION_FOLDER / f"{name_or_path}.section.csv"
    if not p.is_file():
        raise SectionError(f"wheel section {str(name_or_path)!r} not found "
                           f"(presets: {', '.join(available_sections()) or 'none'})")
    stem = p.name[: -len(".section.csv")] if p.name.endswith(".section.csv") else p.stem
    return parse_section_csv(p.read_bytes(), source=p.name, name=stem)


# --------------------------------------------------------------------------------------------
# mesh
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class SectionMesh:
    """Quadratic-triangle mesh of a section.

    Attributes
    ----------
    nodes : ndarray
        (n_nodes, 2) coordinates (r, z) in m; the corner nodes come first.
    elements : ndarray
        (n_elements, 6) node indices: corners 0, 1, 2 (counter-clockwise), then the mid-edge
        nodes of edges 0–1, 1–2, 2–0.
    element_size : float
        Target element size h in m.
    """

    nodes: np.ndarray
    elements: np.ndarray
    element_size: float

    @property
    def n_nodes(self) -> int:
        """Number of nodes."""
        return int(self.nodes.shape[0])

    @property
    def n_elements(self) -> int:
        """Number of elements."""
        return int(self.elements.shape[0])

    def areas(self) -> np.ndarray:
        """Element areas in m²."""
        p = self.nodes[self.elements[:, :3]]
        return 0.5 * ((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1])
                      - (p[:, 2, 0] - p[:, 0, 0]) * (p[:, 1, 1] - p[:, 0, 1]))

    def quality(self) -> np.ndarray:
        """Element shape quality 4√3·A/Σℓ² (1 equilateral, → 0 degenerate)."""
        p = self.nodes[self.elements[:, :3]]
        l2 = sum(np.sum((p[:, (i + 1) % 3] - p[:, i]) ** 2, axis=1) for i in range(3))
        return 4.0 * math.sqrt(3.0) * self.areas() / l2


def _inside(px, py, r, z):
    """Point-in-polygon (even-odd ray casting), vectorised over points."""
    inside = np.zeros(px.shape, dtype=bool)
    r1, z1 = np.roll(r, -1), np.roll(z, -1)
    for a, b, c, d in zip(r, z, r1, z1):
        cond = (b > py) != (d > py)
        with np.errstate(divide="ignore", invalid="ignore"):
            xint = a + (py - b) * (c - a) / (d - b)
        inside ^= cond & (px < xint)
    return inside


def _dist_to_boundary(px, py, r, z):
    d = np.full(px.shape, np.inf)
    r1, z1 = np.roll(r, -1), np.roll(z, -1)
    for a, b, c, e in zip(r, z, r1, z1):
        vx, vy = c - a, e - b
        t = np.clip(((px - a) * vx + (py - b) * vy) / (vx * vx + vy * vy), 0.0, 1.0)
        d = np.minimum(d, np.hypot(px - a - t * vx, py - b - t * vy))
    return d


def mesh_section(section: WheelSection, element_size: float, smoothing: int = 3) -> SectionMesh:
    """Mesh a section with quadratic (6-node) triangles of size ≈ ``element_size``.

    Parameters
    ----------
    section : WheelSection
        The polygon.
    element_size : float
        Target edge length h in m (> 0).
    smoothing : int
        Laplacian smoothing passes of the interior nodes (0: none).

    Returns
    -------
    SectionMesh

    Raises
    ------
    MeshError
        If the triangulation does not conform to the polygon (try a smaller element size).
    """
    h = float(element_size)
    r, z = section.r, section.z
    if not (math.isfinite(h) and h > 0):
        raise MeshError(f"element_size must be a finite number > 0 m, not {element_size!r}")
    span = max(np.ptp(r), np.ptp(z))
    if span / h > 2000:
        raise MeshError(f"element_size {h:g} m is too small for a {span:g} m section (> 2000 elements across)")
    # boundary points
    bpts, segs = [], []
    r1, z1 = np.roll(r, -1), np.roll(z, -1)
    for a, b, c, d in zip(r, z, r1, z1):
        m = max(1, int(math.ceil(math.hypot(c - a, d - b) / h - 1e-9)))
        t = np.arange(m) / m
        bpts.append(np.c_[a + t * (c - a), b + t * (d - b)])
    bpts = np.vstack(bpts)
    nb = len(bpts)
    segs = np.c_[np.arange(nb), (np.arange(nb) + 1) % nb]
    # interior triangular lattice
    dy = h * math.sqrt(3.0) / 2.0
    ys = np.arange(z.min() + dy / 2, z.max(), dy)
    pts = []
    for k, y in enumerate(ys):
        xs = np.arange(r.min() + (0.5 if k % 2 else 0.0) * h + h / 2, r.max(), h)
        pts.append(np.c_[xs, np.full(xs.size, y)])
    ipts = np.vstack(pts) if pts else np.zeros((0, 2))
    if len(ipts):
        keep = _inside(ipts[:, 0], ipts[:, 1], r, z)
        ipts = ipts[keep]
        keep = _dist_to_boundary(ipts[:, 0], ipts[:, 1], r, z) > 0.55 * h
        ipts = ipts[keep]
    pts = np.vstack([bpts, ipts])
    tris = _triangulate(pts, r, z, h)
    for _ in range(max(0, int(smoothing))):
        moved = _smooth(pts, tris, nb)
        new = _triangulate(moved, r, z, h, check=False)
        if new is None:
            break
        pts, tris = moved, new
    _check_conforming(pts, tris, segs, section, h)
    return _quadratic(pts, tris, h)


def _triangulate(pts, r, z, h, check=True):
    try:
        tri = Delaunay(pts)
    except Exception as exc:  # qhull errors
        if not check:
            return None
        raise MeshError(f"triangulation failed: {exc}") from None
    if len(getattr(tri, "coplanar", [])):
        tri = Delaunay(pts, qhull_options="QJ")
    s = tri.simplices
    p = pts[s]
    c = p.mean(axis=1)
    area = 0.5 * ((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1])
                  - (p[:, 2, 0] - p[:, 0, 0]) * (p[:, 1, 1] - p[:, 0, 1]))
    keep = _inside(c[:, 0], c[:, 1], r, z) & (np.abs(area) > 1e-6 * h * h)
    s = s[keep]
    area = area[keep]
    s = np.where((area < 0)[:, None], s[:, [0, 2, 1]], s)
    return s


def _smooth(pts, tris, nb):
    n = len(pts)
    e = np.vstack([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    e = np.vstack([e, e[:, ::-1]])
    A = sp.coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(n, n)).tocsr()
    A.data[:] = 1.0
    deg = np.asarray(A.sum(axis=1)).ravel()
    mean = (A @ pts) / np.maximum(deg, 1)[:, None]
    out = pts.copy()
    out[nb:] = mean[nb:]
    return out


def _check_conforming(pts, tris, segs, section, h):
    if len(tris) == 0:
        raise MeshError(f"no elements: element_size {h:g} m is too coarse for the section")
    edges = np.sort(np.vstack([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]]), axis=1)
    have = set(map(tuple, edges))
    missing = [tuple(sg) for sg in np.sort(segs, axis=1) if tuple(sg) not in have]
    p = pts[tris]
    area = 0.5 * ((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1])
                  - (p[:, 2, 0] - p[:, 0, 0]) * (p[:, 1, 1] - p[:, 0, 1]))
    if missing or np.any(area <= 0) or abs(area.sum() - section.area) > 1e-9 * section.area:
        raise MeshError(f"the mesh of section {section.name} does not conform to its polygon "
                        f"({len(missing)} boundary segments missing, area {area.sum():.6g} vs "
                        f"{section.area:.6g} m²); try a smaller element size than {h:g} m")


def _quadratic(pts, tris, h) -> SectionMesh:
    ne = len(tris)
    e = np.vstack([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    es = np.sort(e, axis=1)
    uniq, inv = np.unique(es, axis=0, return_inverse=True)
    inv = np.asarray(inv).ravel()
    mids = 0.5 * (pts[uniq[:, 0]] + pts[uniq[:, 1]])
    nodes = np.vstack([pts, mids])
    mid_idx = len(pts) + inv.reshape(3, ne).T
    elements = np.c_[tris, mid_idx]
    # drop unused corner points (none expected) by renumbering
    used = np.unique(elements)
    if used.size != len(nodes):
        remap = -np.ones(len(nodes), dtype=int)
        remap[used] = np.arange(used.size)
        nodes, elements = nodes[used], remap[elements]
    return SectionMesh(_ro(nodes), _ro(elements, dtype=np.int64), float(h))


# --------------------------------------------------------------------------------------------
# assembly
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Material:
    """Isotropic linear-elastic material.

    Attributes
    ----------
    youngs_modulus : float
        E in Pa (steel 2.1e11).
    poisson_ratio : float
        ν (steel 0.3).
    density : float
        ρ in kg/m³ (steel 7850).
    """

    youngs_modulus: float = 2.1e11
    poisson_ratio: float = 0.3
    density: float = 7850.0

    def __post_init__(self):
        for k in ("youngs_modulus", "density"):
            v = getattr(self, k)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"material {k} must be a finite number > 0, not {v!r}")
        if not (-1.0 < self.poisson_ratio < 0.5):
            raise ValueError(f"material poisson_ratio must be in (-1, 0.5), not {self.poisson_ratio!r}")

    def elasticity(self) -> np.ndarray:
        """6×6 elasticity matrix for (ε_rr, ε_θθ, ε_zz, γ_rz, γ_rθ, γ_θz), Pa."""
        E, nu = self.youngs_modulus, self.poisson_ratio
        lam = E * nu / ((1 + nu) * (1 - 2 * nu))
        mu = E / (2 * (1 + nu))
        D = np.zeros((6, 6))
        D[:3, :3] = lam
        D[[0, 1, 2], [0, 1, 2]] += 2 * mu
        D[[3, 4, 5], [3, 4, 5]] = mu
        return D


_A1, _B1, _W1 = 0.059715871789770, 0.470142064105115, 0.132394152788506
_A2, _B2, _W2 = 0.797426985353087, 0.101286507323456, 0.125939180544827
#: 7-point degree-5 rule on the unit triangle: area coordinates (L1, L2, L3), weights (sum 1).
_QL = np.array([[1 / 3, 1 / 3, 1 / 3],
                [_A1, _B1, _B1], [_B1, _A1, _B1], [_B1, _B1, _A1],
                [_A2, _B2, _B2], [_B2, _A2, _B2], [_B2, _B2, _A2]])
_QW = np.array([0.225, _W1, _W1, _W1, _W2, _W2, _W2])


def _shape(L):
    L1, L2, L3 = L[:, 0], L[:, 1], L[:, 2]
    N = np.stack([L1 * (2 * L1 - 1), L2 * (2 * L2 - 1), L3 * (2 * L3 - 1),
                  4 * L1 * L2, 4 * L2 * L3, 4 * L3 * L1], axis=1)
    # derivatives with respect to (ξ, η) = (L2, L3), L1 = 1 − ξ − η
    dxi = np.stack([-(4 * L1 - 1), 4 * L2 - 1, 0 * L1, 4 * (L1 - L2), 4 * L3, -4 * L3], axis=1)
    deta = np.stack([-(4 * L1 - 1), 0 * L1, 4 * L3 - 1, -4 * L2, 4 * L2, 4 * (L1 - L3)], axis=1)
    return N, dxi, deta


def _shape_at(mesh: SectionMesh, e: int, point) -> np.ndarray:
    """Shape-function values of element ``e`` at ``point`` (r, z) (straight-sided T6)."""
    p = mesh.nodes[mesh.elements[e, :3]]
    T = np.array([[p[1, 0] - p[0, 0], p[2, 0] - p[0, 0]], [p[1, 1] - p[0, 1], p[2, 1] - p[0, 1]]])
    xi, eta = np.linalg.solve(T, np.asarray(point, dtype=float) - p[0])
    N, _, _ = _shape(np.array([[1 - xi - eta, xi, eta]]))
    return N[0]


@dataclass(frozen=True, eq=False)
class _Assembled:
    K00: sp.csr_matrix
    K01: sp.csr_matrix
    K11: sp.csr_matrix
    Ms: sp.csr_matrix  # scalar (one component) mass ∫ρ NᵀN r dA, without the 2π/π factor


def assemble(mesh: SectionMesh, material: Material):
    """Assemble the n-independent parts of stiffness and mass (vectorised over elements).

    Parameters
    ----------
    mesh : SectionMesh
        The section mesh.
    material : Material
        Elastic constants and density.

    Returns
    -------
    object
        With ``K00``, ``K01``, ``K11`` (3 dof per node, sparse, without the circumferential
        weight) and ``Ms`` (scalar mass ∫ρ NᵀN r dA, per component); K(n) =
        w_n [K00 + n (K01 + K01ᵀ) + n² K11], M(n) = w_n Ms ⊗ I₃, w_0 = 2π, w_n≥1 = π.
    """
    X = mesh.nodes[mesh.elements]  # (E, 6, 2)
    N, dxi, deta = _shape(_QL)  # (Q, 6)
    # Jacobian per element and point: J = [[∂r/∂ξ, ∂r/∂η], [∂z/∂ξ, ∂z/∂η]]
    drdxi = np.einsum("qa,ea->eq", dxi, X[..., 0])
    drdeta = np.einsum("qa,ea->eq", deta, X[..., 0])
    dzdxi = np.einsum("qa,ea->eq", dxi, X[..., 1])
    dzdeta = np.einsum("qa,ea->eq", deta, X[..., 1])
    det = drdxi * dzdeta - drdeta * dzdxi
    if np.any(det <= 0):
        raise MeshError("inverted element (non-positive Jacobian)")
    Nr = (dzdeta[..., None] * dxi[None] - dzdxi[..., None] * deta[None]) / det[..., None]
    Nz = (-drdeta[..., None] * dxi[None] + drdxi[..., None] * deta[None]) / det[..., None]
    rq = np.einsum("qa,ea->eq", N, X[..., 0])  # (E, Q)
    wq = 0.5 * det * _QW[None, :] * rq  # r dA weight
    Nq = np.broadcast_to(N[None], Nr.shape)
    Nor = Nq / rq[..., None]
    E_, Q_ = rq.shape
    B0 = np.zeros((E_, Q_, 6, 18))
    B1 = np.zeros((E_, Q_, 6, 18))
    ir, it, iz = slice(0, 18, 3), slice(1, 18, 3), slice(2, 18, 3)
    B0[:, :, 0, ir] = Nr
    B0[:, :, 1, ir] = Nor
    B0[:, :, 2, iz] = Nz
    B0[:, :, 3, ir] = Nz
    B0[:, :, 3, iz] = Nr
    B0[:, :, 4, it] = Nr - Nor
    B0[:, :, 5, it] = Nz
    B1[:, :, 1, it] = Nor
    B1[:, :, 4, ir] = -Nor
    B1[:, :, 5, iz] = -Nor
    D = material.elasticity()
    DB0 = np.einsum("ij,eqjk->eqik", D, B0)
    DB1 = np.einsum("ij,eqjk->eqik", D, B1)
    k00 = np.einsum("eq,eqji,eqjk->eik", wq, B0, DB0)
    k01 = np.einsum("eq,eqji,eqjk->eik", wq, B0, DB1)
    k11 = np.einsum("eq,eqji,eqjk->eik", wq, B1, DB1)
    ms = material.density * np.einsum("eq,qa,qb->eab", wq, N, N)
    dofs = (3 * mesh.elements[:, :, None] + np.arange(3)[None, None, :]).reshape(E_, 18)
    nd = 3 * mesh.n_nodes
    rows = np.repeat(dofs, 18, axis=1).ravel()
    cols = np.tile(dofs, (1, 18)).ravel()

    def mk(k, n, r_, c_):
        return sp.coo_matrix((k.ravel(), (r_, c_)), shape=(n, n)).tocsr()
    el = mesh.elements
    rs = np.repeat(el, 6, axis=1).ravel()
    cs = np.tile(el, (1, 6)).ravel()
    return _Assembled(mk(k00, nd, rows, cols), mk(k01, nd, rows, cols), mk(k11, nd, rows, cols),
                      mk(ms, mesh.n_nodes, rs, cs))


def _weight(n: int) -> float:
    return 2.0 * math.pi if n == 0 else math.pi


def _matrices(asm, n: int):
    w = _weight(n)
    K = w * (asm.K00 + n * (asm.K01 + asm.K01.T) + (n * n) * asm.K11)
    M = w * sp.kron(asm.Ms, sp.identity(3), format="csr")
    return K.tocsr(), M


def solve_modes(K, M, f_max: float, free_dofs=None, sigma_hz: float = _SIGMA_HZ, k0: int = 12):
    """All eigenpairs K φ = ω² M φ with f = ω/2π ≤ ``f_max`` (shift-invert ``eigsh``).

    Parameters
    ----------
    K, M : sparse matrix
        Stiffness (N/m) and mass (kg), symmetric; M positive definite.
    f_max : float
        Highest natural frequency wanted, Hz.
    free_dofs : array_like of int, optional
        Unconstrained dofs (default all); the others are fixed at 0.
    sigma_hz : float
        The shift is σ = −(2π sigma_hz)² (slightly below 0).
    k0 : int
        First number of modes asked for (doubled until f_max is passed).

    Returns
    -------
    frequency_hz : ndarray
        (m,) natural frequencies in Hz (negative for numerically negative ω², i.e. rigid modes).
    vectors : ndarray
        (n_dofs, m) mass-normalised mode shapes (zeros at fixed dofs).
    """
    ndof = K.shape[0]
    idx = np.arange(ndof) if free_dofs is None else np.asarray(free_dofs)
    Kf = K[idx][:, idx].tocsc()
    Mf = M[idx][:, idx].tocsc()
    sigma = -(2 * math.pi * sigma_hz) ** 2
    lu = splu((Kf - sigma * Mf).tocsc())
    nf = Kf.shape[0]
    op = LinearOperator((nf, nf), matvec=lu.solve, dtype=float)
    lim = (2 * math.pi * f_max) ** 2
    k = max(1, min(k0, nf - 2))
    v0 = np.ones(nf)
    while True:
        ncv = min(nf, max(2 * k + 1, k + 24))
        vals, vecs = eigsh(Kf, k=k, M=Mf, sigma=sigma, which="LM", OPinv=op, v0=v0, ncv=ncv,
                           tol=1e-9)
        order = np.argsort(vals)
        vals, vecs = vals[order], vecs[:, order]
        if vals[-1] > lim or k >= nf - 2:
            break
        k = min(2 * k, nf - 2)
    keep = vals <= lim
    vals, vecs = vals[keep], vecs[:, keep]
    # mass-normalise (ARPACK's vectors are already, to its tolerance)
    vecs = vecs / np.sqrt(np.einsum("ik,ik->k", vecs, Mf @ vecs))[None, :]
    full = np.zeros((ndof, vals.size))
    full[idx] = vecs
    f = np.sign(vals) * np.sqrt(np.abs(vals)) / (2 * math.pi)
    return f, full


# --------------------------------------------------------------------------------------------
# modes, classification, contact
# --------------------------------------------------------------------------------------------
def default_damping(n) -> np.ndarray:
    """Modal damping ratio by order n: 1e-3 (n = 0), 1e-2 (n = 1), 1e-4 (n ≥ 2).

    Parameters
    ----------
    n : array_like of int
        Circumferential orders (nodal diameters).

    Returns
    -------
    ndarray
    """
    n = np.asarray(n)
    return np.where(n == 0, 1e-3, np.where(n == 1, 1e-2, 1e-4))


def classify_mode(mesh: SectionMesh, Ms, shape) -> tuple[str, int, np.ndarray]:
    """Family and nodal circles of one mode (rules in the module notes).

    Parameters
    ----------
    mesh : SectionMesh
        The mesh.
    Ms : sparse matrix
        Scalar mass matrix (n_nodes × n_nodes).
    shape : ndarray
        (n_nodes, 3) mode amplitudes (U_r, U_θ, U_z).

    Returns
    -------
    family : str
        ``axial``, ``radial`` or ``circumferential``.
    nodal_circles : int
    fractions : ndarray
        Kinetic-energy fractions (e_r, e_θ, e_z).
    """
    e = np.array([shape[:, c] @ (Ms @ shape[:, c]) for c in range(3)])
    frac = e / e.sum()
    c = int(np.argmax(frac))
    family = ("radial", "circumferential", "axial")[c]
    mlump = np.abs(np.asarray(Ms.sum(axis=1)).ravel())  # only for averaging within a band
    r = mesh.nodes[:, 0]
    h = mesh.element_size
    nb = max(3, int(round(np.ptp(r) / h)))
    edges = np.linspace(r.min(), r.max() + 1e-12, nb + 1)
    b = np.clip(np.searchsorted(edges, r, side="right") - 1, 0, nb - 1)
    wsum = np.bincount(b, weights=mlump, minlength=nb)
    prof = np.bincount(b, weights=mlump * shape[:, c], minlength=nb) / np.maximum(wsum, 1e-300)
    sig = prof[np.abs(prof) > 0.1 * np.abs(prof).max()]
    circles = int(np.sum(np.sign(sig[1:]) != np.sign(sig[:-1])))
    return family, circles, frac


@dataclass(frozen=True, eq=False)
class FEModes:
    """Modes of an axisymmetric FE wheel (one entry per mode; n ≥ 1 entries are the cos set).

    Attributes
    ----------
    section : WheelSection
    material : Material
    mesh : SectionMesh
    boundary : str
        ``hub_clamped`` or ``free``.
    order : ndarray of int
        Circumferential order n (nodal diameters) of each mode.
    frequency_hz : ndarray
        Natural frequencies in Hz (rigid modes of a free body ≈ 0, possibly slightly negative).
    family : ndarray of str
        ``axial`` / ``radial`` / ``circumferential``.
    nodal_circles : ndarray of int
    energy_fractions : ndarray
        (n_modes, 3) kinetic-energy fractions (e_r, e_θ, e_z).
    shapes : ndarray
        (n_modes, n_nodes, 3) mass-normalised amplitudes (U_r, U_θ, U_z), m/√kg.
    mass_kg : float
        Total mass from the FE mass matrix.
    contact_z : float
        Axial position of the contact from the web plane, m.
    contact_r : float
        Rolling radius (outermost section point at contact_z), m.
    contact_shape : ndarray
        (n_modes, 3) amplitudes (U_r, U_θ, U_z) at the contact.
    n_max : int
        Highest order solved.
    f_max : float
        Highest frequency asked for, Hz.
    """

    section: WheelSection
    material: Material
    mesh: SectionMesh
    boundary: str
    order: np.ndarray
    frequency_hz: np.ndarray
    family: np.ndarray
    nodal_circles: np.ndarray
    energy_fractions: np.ndarray
    shapes: np.ndarray
    mass_kg: float
    contact_z: float
    contact_r: float
    contact_shape: np.ndarray = field(repr=False)
    n_max: int = 0
    f_max: float = 0.0

    def __len__(self) -> int:
        return int(self.frequency_hz.size)

    @property
    def vertical_modal_mass(self) -> np.ndarray:
        """Modal mass for vertical (radial) motion at the contact, 1/U_r², kg (inf if none)."""
        with np.errstate(divide="ignore"):
            return 1.0 / self.contact_shape[:, 0] ** 2

    @property
    def lateral_modal_mass(self) -> np.ndarray:
        """Modal mass for lateral (axial) motion at the contact, 1/U_z², kg (inf if none)."""
        with np.errstate(divide="ignore"):
            return 1.0 / self.contact_shape[:, 2] ** 2

    def flexible(self, min_hz: float = 1.0) -> np.ndarray:
        """Mask of the flexible modes (frequency above ``min_hz``).

        Parameters
        ----------
        min_hz : float
            Threshold in Hz separating rigid-body modes.

        Returns
        -------
        ndarray of bool
        """
        return self.frequency_hz > min_hz

    def table(self) -> list[dict]:
        """One dict per mode (n, family, circles, f, modal masses, energy fractions)."""
        out = []
        for i in range(len(self)):
            out.append(dict(n=int(self.order[i]), family=str(self.family[i]),
                            nodal_circles=int(self.nodal_circles[i]),
                            frequency_hz=float(self.frequency_hz[i]),
                            vertical_mass_kg=float(self.vertical_modal_mass[i]),
                            lateral_mass_kg=float(self.lateral_modal_mass[i]),
                            e_r=float(self.energy_fractions[i, 0]),
                            e_theta=float(self.energy_fractions[i, 1]),
                            e_z=float(self.energy_fractions[i, 2])))
        return out


def _contact_weights(mesh: SectionMesh, section: WheelSection, contact_z: float):
    rc = section.outer_radius_at(contact_z)
    pt = np.array([rc - 1e-9 * max(1.0, rc), contact_z])
    p = mesh.nodes[mesh.elements[:, :3]]
    # barycentric coordinates of pt in every element; pick the one containing it
    v0, v1, v2 = p[:, 0], p[:, 1], p[:, 2]
    d = (v1[:, 0] - v0[:, 0]) * (v2[:, 1] - v0[:, 1]) - (v2[:, 0] - v0[:, 0]) * (v1[:, 1] - v0[:, 1])
    l2 = ((pt[0] - v0[:, 0]) * (v2[:, 1] - v0[:, 1]) - (v2[:, 0] - v0[:, 0]) * (pt[1] - v0[:, 1])) / d
    l3 = ((v1[:, 0] - v0[:, 0]) * (pt[1] - v0[:, 1]) - (pt[0] - v0[:, 0]) * (v1[:, 1] - v0[:, 1])) / d
    l1 = 1 - l2 - l3
    worst = np.minimum(np.minimum(l1, l2), l3)
    e = int(np.argmax(worst))
    if worst[e] < -1e-6:
        raise ValueError(f"contact point ({rc:g}, {contact_z:g}) m is not in the mesh")
    return rc, mesh.elements[e], _shape_at(mesh, e, pt)


def _compute(section: WheelSection, material: Material, element_size: float, n_max: int,
             f_max: float, boundary: str, contact_z: float) -> FEModes:
    return with_contact(_solve_wheel(section, material, element_size, n_max, f_max, boundary),
                        contact_z)


def _solve_wheel(section: WheelSection, material: Material, element_size: float, n_max: int,
                 f_max: float, boundary: str) -> FEModes:
    """Mesh, assemble, solve and classify; the contact fields are those of the web plane z = 0
    if it cuts the section, else of the section's mid-plane (:func:`with_contact` moves them)."""
    if boundary not in BOUNDARIES:
        raise ValueError(f"boundary must be one of {', '.join(BOUNDARIES)}, not {boundary!r}")
    if not (isinstance(n_max, (int, np.integer)) and 0 <= n_max <= 20):
        raise ValueError(f"n_max must be a whole number 0 … 20, not {n_max!r}")
    if not (math.isfinite(f_max) and 1.0 <= f_max <= 50e3):
        raise ValueError(f"f_max must be in 1 Hz … 50 kHz, not {f_max!r}")
    mesh = mesh_section(section, element_size)
    asm = assemble(mesh, material)
    nn = mesh.n_nodes
    if boundary == "hub_clamped":
        rmin = section.r.min()
        fixed = np.flatnonzero(mesh.nodes[:, 0] <= rmin + 1e-9 * max(1.0, rmin))
        mask = np.ones(3 * nn, dtype=bool)
        mask[(3 * fixed[:, None] + np.arange(3)).ravel()] = False
        free = np.flatnonzero(mask)
    else:
        free = None
    orders, freqs, shapes = [], [], []
    k0 = 16
    for n in range(n_max + 1):
        K, M = _matrices(asm, n)
        f, V = solve_modes(K, M, f_max, free, k0=k0)
        k0 = max(4, f.size + 4)  # fewer modes per n as n grows: a good first guess
        orders.append(np.full(f.size, n))
        freqs.append(f)
        shapes.append(V.T.reshape(f.size, nn, 3))
    order = np.concatenate(orders)
    freq = np.concatenate(freqs)
    shp = np.concatenate(shapes, axis=0)
    fam, circ, frac = [], [], []
    for s in shp:
        a, b, c = classify_mode(mesh, asm.Ms, s)
        fam.append(a)
        circ.append(b)
        frac.append(c)
    mass = float(_weight(0) * asm.Ms.sum())
    z0 = 0.0 if section.z.min() < 0.0 < section.z.max() else 0.5 * (section.z.min() + section.z.max())
    rc, cnodes, cw = _contact_weights(mesh, section, z0)
    cshape = np.einsum("a,kac->kc", cw, shp[:, cnodes, :])
    return FEModes(section=section, material=material, mesh=mesh, boundary=boundary,
                   order=_ro(order, int), frequency_hz=_ro(freq), family=_ro(fam, object),
                   nodal_circles=_ro(circ, int), energy_fractions=_ro(np.array(frac)),
                   shapes=_ro(shp), mass_kg=mass, contact_z=float(z0), contact_r=rc,
                   contact_shape=_ro(cshape), n_max=int(n_max), f_max=float(f_max))


def with_contact(modes: FEModes, contact_z: float) -> FEModes:
    """The same modes with the contact moved to ``contact_z`` (no new FE solve).

    Only the contact fields change (``contact_z``, ``contact_r``, ``contact_shape``: the mode
    shapes interpolated at the new point); mesh, frequencies and shapes are shared.

    Parameters
    ----------
    modes : FEModes
        Solved modes.
    contact_z : float
        Axial position of the contact from the web plane, m (on the tread).

    Returns
    -------
    FEModes
    """
    rc, cnodes, cw = _contact_weights(modes.mesh, modes.section, float(contact_z))
    cshape = np.einsum("a,kac->kc", cw, modes.shapes[:, cnodes, :])
    return replace(modes, contact_z=float(contact_z), contact_r=rc, contact_shape=_ro(cshape))


@register
@functools.lru_cache(maxsize=4)
def _solved(section_key, material: Material, element_size: float, n_max: int, f_max: float,
            boundary: str) -> FEModes:
    name, source, r, z = section_key
    section = WheelSection(np.array(r), np.array(z), name=name, source=source)
    return _solve_wheel(section, material, element_size, n_max, f_max, boundary)


@register
@functools.lru_cache(maxsize=16)
def _cached(section_key, material: Material, element_size: float, n_max: int, f_max: float,
            boundary: str, contact_z: float) -> FEModes:
    # the FE solve is cached without the contact: a new contact offset only re-interpolates
    return with_contact(_solved(section_key, material, element_size, n_max, f_max, boundary),
                        contact_z)


def wheel_fe_modes(section: WheelSection, material: Material | None = None, *,
                   element_size: float = 0.008, n_max: int = 10, f_max: float = 6000.0,
                   boundary: str = "hub_clamped", contact_z: float = 0.0) -> FEModes:
    """Modes of the axisymmetric FE wheel for n = 0 … n_max up to f_max (cached).

    Parameters
    ----------
    section : WheelSection
        The cross-section polygon.
    material : Material, optional
        Default steel (E = 210 GPa, ν = 0.3, ρ = 7850 kg/m³).
    element_size : float
        Target element edge h in m (default 8 mm: 3–4 quadratic elements through a 30 mm web).
    n_max : int
        Highest circumferential order (nodal diameters).
    f_max : float
        Highest natural frequency kept, Hz.
    boundary : {"hub_clamped", "free"}
        Bore fixed, or a free body (verification).
    contact_z : float
        Axial position of the contact from the web plane, m (on the tread).

    Returns
    -------
    FEModes
        Cached on the section geometry and every other argument (``railnoise_app.caches``);
        the FE solve itself is cached without ``contact_z``, so a new contact position costs
        only the interpolation of the shapes there (:func:`with_contact`).
    """
    material = material or Material()
    key = (section.name, tuple(section.source)) + section.key()
    return _cached(key, material, float(element_size), int(n_max), float(f_max), str(boundary),
                   float(contact_z))


def contact_receptance(modes: FEModes, frequency_hz, damping_ratio=None, *, min_hz: float = 1.0) -> np.ndarray:
    """Point and cross receptances at the contact, e^{iωt}, m/N.

    Parameters
    ----------
    modes : FEModes
        The wheel's modes.
    frequency_hz : array_like
        Frequencies in Hz (> 0), shape (nf,).
    damping_ratio : array_like, optional
        ζ per mode (default :func:`default_damping` of the mode's n); η = 2ζ.
    min_hz : float
        Modes at or below this frequency (rigid-body modes of a free body) are left out.

    Returns
    -------
    ndarray
        (nf, 3, 3) complex α_ij for i, j ∈ (radial = vertical, circumferential =
        longitudinal, axial = lateral), cos and sin partners counted as in the module notes.
    """
    f = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
    if np.any(~np.isfinite(f)) or np.any(f <= 0):
        raise ValueError("frequency_hz must be finite and > 0 Hz")
    keep = modes.flexible(min_hz)
    n = modes.order[keep]
    zeta = default_damping(n) if damping_ratio is None else np.asarray(damping_ratio, float)[keep]
    wk2 = (2 * np.pi * modes.frequency_hz[keep]) ** 2
    U = modes.contact_shape[keep]
    cos = np.c_[U[:, 0], np.where(n == 0, U[:, 1], 0.0), U[:, 2]]
    sin = np.c_[np.zeros(n.size), np.where(n == 0, 0.0, -U[:, 1]), np.zeros(n.size)]
    w2 = (2 * np.pi * f) ** 2
    den = 1.0 / (wk2[None, :] * (1 + 2j * zeta[None, :]) - w2[:, None])  # (nf, K)
    out = np.einsum("fk,ki,kj->fij", den, cos, cos) + np.einsum("fk,ki,kj->fij", den, sin, sin)
    return out


def kirchhoff_plate_frequency(lambda2: float, radius: float, thickness: float,
                              material: Material) -> float:
    """Kirchhoff plate natural frequency f = λ²/(2π a²) √(D/(ρh)), D = E h³/(12(1−ν²)), Hz.

    Parameters
    ----------
    lambda2 : float
        Frequency parameter λ² (Leissa, *Vibration of Plates*).
    radius : float
        Plate radius a in m.
    thickness : float
        Thickness h in m.
    material : Material
        E, ν, ρ.

    Returns
    -------
    float
    """
    E, nu, rho = material.youngs_modulus, material.poisson_ratio, material.density
    D = E * thickness**3 / (12 * (1 - nu**2))
    return lambda2 / (2 * math.pi * radius**2) * math.sqrt(D / (rho * thickness))


def _table_rows(modes: FEModes, max_modal_mass: float, min_hz: float):
    """Rows (index, family, n, circles, radiation) of the modal-table export, by frequency."""
    keep = np.flatnonzero(modes.flexible(min_hz))
    mv = modes.vertical_modal_mass
    dropped_mass, reindexed, rows = [], [], []
    used = set()
    # the modes that move the contact most get their own (family, n, circles) key first
    for i in sorted(keep, key=lambda k: mv[k]):
        fam = str(modes.family[i])
        fam_out = "axial" if fam == "axial" else "radial"
        rad = {"axial": "axial", "radial": "radial"}.get(fam, "none")
        if not (mv[i] <= max_modal_mass):
            dropped_mass.append(i)
            continue
        n, c = int(modes.order[i]), min(int(modes.nodal_circles[i]), 5)
        if (fam_out, n, c) in used:
            free = [k for k in range(6) if (fam_out, n, k) not in used]
            if not free:
                dropped_mass.append(i)
                continue
            c = min(free, key=lambda k: (abs(k - c), k))
            reindexed.append((i, c))
        used.add((fam_out, n, c))
        rows.append((i, fam_out, n, c, rad))
    rows.sort(key=lambda t: (modes.frequency_hz[t[0]], t[0]))
    return rows, dropped_mass, reindexed


def exported_mode_indices(modes: FEModes, *, max_modal_mass: float = 1e7,
                          min_hz: float = 1.0) -> np.ndarray:
    """Indices of the FE modes that :func:`modal_table_text` exports, in the table's row order.

    Row j of the exported table (as read by
    :func:`~railnoise_app.physics.wheel_modal.parse_wheel_modes_csv`, sorted by frequency) is
    FE mode ``exported_mode_indices(modes)[j]``.

    Parameters
    ----------
    modes : FEModes
        FE modes (clamped hub).
    max_modal_mass : float
        Largest vertical modal mass exported, kg (as :func:`modal_table_text`).
    min_hz : float
        Modes at or below this frequency are rigid-body modes and left out.

    Returns
    -------
    ndarray of int
    """
    rows, _, _ = _table_rows(modes, max_modal_mass, min_hz)
    return np.array([r[0] for r in rows], dtype=int)


def modal_table_text(modes: FEModes, *, damping_ratio=None, max_modal_mass: float = 1e7,
                     source_lines=(), min_hz: float = 1.0) -> str:
    """The flexible modes as a modal-wheel CSV (format of :mod:`~railnoise_app.physics.wheel_modal`).

    Family ``axial`` → radiation ``axial``; ``radial`` → ``radial``; ``circumferential`` →
    family ``radial``, radiation ``none`` (tangential tread motion radiates little). Modes whose
    vertical modal mass exceeds ``max_modal_mass`` (no vertical participation) are left out. The
    reader wants (family, n, circles) unique: of modes sharing a key the one with the smallest
    vertical modal mass keeps it and the others get the nearest free circles number (the
    circles are not used by the noise chain). Both are listed in ``# source:`` lines.

    Parameters
    ----------
    modes : FEModes
        FE modes (clamped hub).
    damping_ratio : array_like, optional
        ζ per mode (default :func:`default_damping`).
    max_modal_mass : float
        Largest vertical modal mass exported, kg (the reader's limit is 1e7 kg).
    source_lines : sequence of str
        Extra ``# source:`` lines (first).
    min_hz : float
        Modes at or below this frequency are rigid-body modes and left out.

    Returns
    -------
    str
    """
    zeta = default_damping(modes.order) if damping_ratio is None else np.asarray(damping_ratio, float)
    mv = modes.vertical_modal_mass
    rows, dropped_mass, reindexed = _table_rows(modes, max_modal_mass, min_hz)
    sec, mat = modes.section, modes.material
    hub, rim = sec.parts()
    m = modes.mesh
    # part masses from element masses by centroid radius
    X = m.nodes[m.elements[:, :3]]
    cr = X[:, :, 0].mean(axis=1)
    area = m.areas()
    em = 2 * np.pi * mat.density * area * cr  # exact for straight-sided triangles
    tyre = float(em[cr >= rim].sum())
    web = float(em[(cr >= hub) & (cr < rim)].sum())
    tread = sec.width_at(modes.contact_r - 0.01)

    def desc(ix):
        def mass(i):
            return f"m_v={mv[i]:.3g} kg" if mv[i] < 1e12 else "no radial motion at the contact"
        return "; ".join(f"{modes.family[i]} n={modes.order[i]} c={modes.nodal_circles[i]} "
                         f"{modes.frequency_hz[i]:.0f} Hz ({mass(i)})" for i in sorted(ix))
    lines = [f"# source: {s}" for s in source_lines]
    lines += [
        f"# source: axisymmetric FE (railnoise_app.physics.wheel_fe): section '{sec.name}', "
        f"{m.n_elements} quadratic triangles (h = {m.element_size * 1e3:g} mm), E = "
        f"{mat.youngs_modulus:.4g} Pa, nu = {mat.poisson_ratio:g}, rho = {mat.density:g} kg/m3, "
        f"boundary {modes.boundary}, n = 0..{modes.n_max}, every mode up to "
        f"{modes.f_max:.0f} Hz; FE mass {modes.mass_kg:.1f} kg.",
        f"# source: contact on the tread at z = {modes.contact_z * 1e3:g} mm from the web plane, "
        f"rolling radius {modes.contact_r * 1e3:.1f} mm; modal_mass_kg = 1/U_r^2 of the "
        f"mass-normalised mode (cos partner) there.",
        "# source: families from the kinetic energy split (largest of radial/circumferential/axial); "
        "nodal circles = sign changes of the band-averaged dominant component from bore to tread; "
        "circumferential modes exported as family radial with radiation_model none.",
        "# source: damping ratios assumed (physics.md 5a): 1e-3 for n = 0, 1e-2 for n = 1, "
        "1e-4 for n >= 2.",
    ]
    if section_src := [s for s in sec.source]:
        lines.append("# source: section geometry: " + " | ".join(section_src)[:1500])
    if dropped_mass:
        lines.append(f"# source: left out (vertical modal mass > {max_modal_mass:g} kg): "
                     + desc(dropped_mass))
    if reindexed:
        lines.append("# source: nodal_circles re-indexed to keep (family, n, circles) unique (the "
                     "reader's key; the noise chain does not use the circles): "
                     + "; ".join(f"{modes.family[i]} n={modes.order[i]} {modes.frequency_hz[i]:.0f} Hz "
                                 f"counted {modes.nodal_circles[i]} -> {c}" for i, c in reindexed))
    lines.append("# units: frequency_hz = natural frequency in Hz; modal_mass_kg = modal mass in kg "
                 "for the vertical displacement at the contact point; damping_ratio = modal damping "
                 "ratio zeta (loss factor 2 zeta); nodal_diameters, nodal_circles = integers; "
                 "family = axial | radial; radiation_model = axial | radial | none")
    lines.append(f"# geometry: radius_m = {modes.contact_r:.4f}; tread_width_m = {tread:.4f}; "
                 f"hub_radius_m = {hub:.4f}; tyre_mass_kg = {tyre:.1f}; web_mass_kg = {web:.1f}")
    lines.append("family,nodal_diameters,nodal_circles,frequency_hz,modal_mass_kg,damping_ratio,radiation_model")
    for i, fam_out, n, c, rad in rows:
        lines.append(f"{fam_out},{n},{c},{modes.frequency_hz[i]:.1f},{max(mv[i], 0.1):.4g},"
                     f"{zeta[i]:.3g},{rad}")
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------------------------
# radiation by the axisymmetric BEM (issue 12; physics/bem_axi.py)
# --------------------------------------------------------------------------------------------
#: How the BEM treats the bore: ``plugged`` (default) — the axle fills it: the bore face is not
#: a radiating surface and the hub's side faces are continued to the axis by rigid, motionless
#: discs (the axle's cut ends, zero normal velocity); ``open`` — the bare wheel with an open
#: hole (the bore is a duct through the hub, whose resonances, e.g. open–open at c/2L ≈ 1 kHz
#: and the n = 1 cut-on at 1.84 c/(2π r_bore) ≈ 1.06 kHz for the 920 mm wheel, are not the
#: wheel's).
BORE_MODELS = ("plugged", "open")


def section_boundary_elements(mesh: SectionMesh, subdivide: int = 1, bore: str = "plugged"):
    """Boundary elements of the FE section mesh for :mod:`railnoise_app.physics.bem_axi`.

    The boundary edges of the quadratic triangles (edges used by one element only, in the
    triangle's counter-clockwise sense, so the outward normal is ``(t_z, −t_r)``), each split
    into ``subdivide`` straight BEM elements. With ``bore = "plugged"`` the edges on the bore
    (both corners at the smallest radius) are replaced by two radial lines from the bore's
    ends to the axis (elements of about the FE element size, ``subdivide`` per size), see
    :data:`BORE_MODELS`.

    Parameters
    ----------
    mesh : SectionMesh
        The FE mesh of the section.
    subdivide : int
        BEM elements per FE boundary edge (≥ 1).
    bore : {"plugged", "open"}
        Treatment of the bore.

    Returns
    -------
    boundary : AxiBoundary
        The BEM elements.
    edge_nodes : ndarray
        (n_bem, 3) FE node indices (start corner, mid-edge node, end corner) of the parent edge;
        −1 for the plug elements (no FE surface: zero velocity).
    t_range : ndarray
        (n_bem, 2) parameter range of the BEM element on its parent edge (t ∈ [−1, 1] from
        the start to the end corner).
    """
    from .bem_axi import AxiBoundary

    s = int(subdivide)
    if s < 1:
        raise ValueError(f"subdivide must be an integer >= 1, not {subdivide!r}")
    if bore not in BORE_MODELS:
        raise ValueError(f"bore must be one of {', '.join(BORE_MODELS)}, not {bore!r}")
    el = mesh.elements
    edges = np.vstack([el[:, [0, 3, 1]], el[:, [1, 4, 2]], el[:, [2, 5, 0]]])  # (start, mid, end)
    key = np.sort(edges[:, [0, 2]], axis=1)
    _, inv, cnt = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    bedges = edges[cnt[np.asarray(inv).ravel()] == 1]
    plug_start, plug_end = np.zeros((0, 2)), np.zeros((0, 2))
    if bore == "plugged":
        r = mesh.nodes[:, 0]
        rmin = r.min()
        tol = 1e-9 * max(1.0, rmin)
        on_bore = (r[bedges[:, 0]] <= rmin + tol) & (r[bedges[:, 2]] <= rmin + tol)
        if np.any(on_bore):
            zb = mesh.nodes[bedges[on_bore]][:, [0, 2], 1]
            # the bore runs (with the body on its left) from its first to its last corner
            up = zb[:, 1] > zb[:, 0]
            if not (np.all(up) or not np.any(up)):
                raise MeshError("the bore of the section is not one straight face at the smallest radius")
            z1, z2 = (zb.min(), zb.max()) if np.all(up) else (zb.max(), zb.min())
            m = max(1, int(math.ceil(rmin / mesh.element_size - 1e-9))) * s
            t = np.linspace(0.0, 1.0, m + 1)
            rr = rmin * (1.0 - t)  # rmin → 0
            a1 = np.c_[rr[:-1], np.full(m, z1)]  # (rmin, z1) → (0, z1)
            b1 = np.c_[rr[1:], np.full(m, z1)]
            a2 = np.c_[rr[::-1][:-1], np.full(m, z2)]  # (0, z2) → (rmin, z2)
            b2 = np.c_[rr[::-1][1:], np.full(m, z2)]
            plug_start, plug_end = np.vstack([a1, a2]), np.vstack([b1, b2])
            bedges = bedges[~on_bore]
    t = np.linspace(-1.0, 1.0, s + 1)
    t0 = np.tile(t[:-1], len(bedges))
    t1 = np.tile(t[1:], len(bedges))
    nodes3 = np.repeat(bedges, s, axis=0)
    pa = mesh.nodes[nodes3[:, 0]]
    pb = mesh.nodes[nodes3[:, 2]]
    start = pa + (0.5 * (t0 + 1.0))[:, None] * (pb - pa)
    end = pa + (0.5 * (t1 + 1.0))[:, None] * (pb - pa)
    npl = plug_start.shape[0]
    start, end = np.vstack([start, plug_start]), np.vstack([end, plug_end])
    nodes3 = np.vstack([nodes3, -np.ones((npl, 3), dtype=nodes3.dtype)])
    tr = np.vstack([np.c_[t0, t1], np.tile([-1.0, 1.0], (npl, 1))])
    return AxiBoundary(start, end), nodes3, tr


def mode_normal_velocity(modes: FEModes, index=None, *, subdivide: int = 1, bore: str = "plugged"):
    """Normal-displacement amplitudes of modes on the BEM boundary elements.

    ``U_n = U_r n_r + U_z n_z`` (the circumferential U_θ is tangential), interpolated with the
    quadratic edge shape functions and averaged over each BEM element with the weight r
    (the L2 projection onto constant elements for the surface measure r dl dθ). The normal
    velocity of the mode is ``iω U_n cos nθ`` (cos set; the sin partner radiates the same).

    Parameters
    ----------
    modes : FEModes
        The wheel's modes.
    index : array_like of int, optional
        Modes to take (default all).
    subdivide : int
        BEM elements per FE boundary edge.
    bore : {"plugged", "open"}
        Treatment of the bore (:data:`BORE_MODELS`); the plug elements have zero velocity.

    Returns
    -------
    boundary : AxiBoundary
        The BEM elements.
    un : ndarray
        (n_bem, n_selected) normal-displacement amplitudes (mass-normalised shapes), m/√kg.
    """
    idx = np.arange(len(modes)) if index is None else np.atleast_1d(np.asarray(index, dtype=int))
    bnd, nodes3, tr = section_boundary_elements(modes.mesh, subdivide, bore)
    plug = nodes3[:, 0] < 0
    nodes3 = np.where(plug[:, None], 0, nodes3)
    nrm = bnd.normals
    g, gw = np.polynomial.legendre.leggauss(4)
    un = np.zeros((bnd.n_elements, idx.size))
    wsum = np.zeros(bnd.n_elements)
    sh = modes.shapes[idx]  # (m, n_nodes, 3)
    Ua = sh[:, nodes3[:, 0], :]
    Um = sh[:, nodes3[:, 1], :]
    Ub = sh[:, nodes3[:, 2], :]
    ra = modes.mesh.nodes[nodes3[:, 0], 0]
    rb = modes.mesh.nodes[nodes3[:, 2], 0]
    for x, w in zip(g, gw):
        t = 0.5 * (tr[:, 0] + tr[:, 1]) + 0.5 * x * (tr[:, 1] - tr[:, 0])
        Na, Nm, Nb = 0.5 * t * (t - 1.0), 1.0 - t * t, 0.5 * t * (t + 1.0)
        U = Na[None, :, None] * Ua + Nm[None, :, None] * Um + Nb[None, :, None] * Ub
        r = 0.5 * (1.0 - t) * ra + 0.5 * (1.0 + t) * rb
        un += (w * r)[:, None] * (U[:, :, 0] * nrm[:, 0] + U[:, :, 2] * nrm[:, 1]).T
        wsum += w * r
    un = un / wsum[:, None]
    un[plug] = 0.0
    return bnd, un


def mode_radiation_efficiency(modes: FEModes, frequency_hz, index=None, *,
                              sound_speed: float = 343.0, chief=12, subdivide: int = 1,
                              bore: str = "plugged") -> np.ndarray:
    """Radiation efficiency of FE wheel modes by the axisymmetric BEM (issue 12).

    Each mode radiates with its own surface normal velocity ``iω U_n(r, z) cos nθ`` over the
    whole surface of the wheel (the bore plugged by a motionless axle stub by default, see
    :data:`BORE_MODELS`; no rail, free field); ``σ =
    W/(ρc S ⟨v²⟩)`` with S the whole surface and ⟨v²⟩ the exact surface mean square of the
    mode (:func:`railnoise_app.physics.bem_axi.radiation_efficiency`; CHIEF points against
    irregular frequencies). One BEM assembly per frequency serves all orders and modes.
    Modes without normal motion (n = 0 torsion) get σ = 0.

    Parameters
    ----------
    modes : FEModes
        The wheel's modes.
    frequency_hz : array_like
        Frequencies in Hz (> 0), shape (nf,).
    index : array_like of int, optional
        Modes to evaluate (default all).
    sound_speed : float
        c0 in m/s.
    chief : int or array_like or None
        CHIEF points (count for :func:`~railnoise_app.physics.bem_axi.default_chief_points`,
        explicit (m, 2) array in m, or None).
    subdivide : int
        BEM elements per FE boundary edge (the FE edge ≈ element_size, 8 mm by default:
        ≥ 8 elements per wavelength up to 5 kHz).
    bore : {"plugged", "open"}
        Treatment of the bore (:data:`BORE_MODELS`).

    Returns
    -------
    ndarray
        (n_selected, nf) σ (-); the surface area is ``boundary.area`` of
        :func:`mode_normal_velocity`.
    """
    from . import bem_axi

    f = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
    if np.any(~np.isfinite(f)) or np.any(f <= 0):
        raise ValueError("frequency_hz must be finite and > 0 Hz")
    if not (math.isfinite(sound_speed) and sound_speed > 0):
        raise ValueError(f"sound_speed must be > 0 m/s, not {sound_speed!r}")
    idx = np.arange(len(modes)) if index is None else np.atleast_1d(np.asarray(index, dtype=int))
    bnd, un = mode_normal_velocity(modes, idx, subdivide=subdivide, bore=bore)
    A = bnd.ring_weights
    norm2 = (un ** 2 * A[:, None]).sum(axis=0)
    full2 = np.einsum("kac,a->k", modes.shapes[idx] ** 2, np.ones(modes.mesh.n_nodes))
    moving = norm2 > 1e-16 * np.maximum(full2, 1e-300) * A.sum()
    orders = modes.order[idx]
    need = tuple(sorted(set(int(n) for n in orders[moving])))
    out = np.zeros((idx.size, f.size))
    if not need:
        return out
    cp = bem_axi.default_chief_points(bnd, chief) if np.isscalar(chief) and chief else chief
    for i, fi in enumerate(f):
        k = 2.0 * np.pi * fi / sound_speed
        mats = bem_axi.assemble(bnd, k, need, cp)
        for n in need:
            sel = np.flatnonzero((orders == n) & moving)
            out[sel, i] = bem_axi.radiation_efficiency(bnd, k, n, un[:, sel], matrices=mats)
    return out
