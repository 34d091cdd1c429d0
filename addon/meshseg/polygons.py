"""Segmentation of a polygon mesh as an editor stores it (SPEC 1): polygons triangulated by the
caller, vertices that no polygon uses, loose edges. The core segments triangles of the used
vertices only; the results come back per original polygon and per original vertex.

Choices, for what the core leaves open:
- A polygon split into triangles takes the segment holding most of its triangles' area (a
  boundary may run along a polygon's internal diagonal; the polygon then goes to one side).
- A vertex takes the segment holding most of its polygons' area (ties: the lower label), as
  the core does for triangles, so every vertex is in exactly one segment.
- A loose vertex (in no polygon: isolated, or only on loose edges) takes the segment of the
  nearest vertex that is in a polygon. So every vertex still has exactly one segment.
- Segments are numbered 0..S-1 in the core's order; a segment that lost all its polygons to
  the area vote disappears and the numbers close up.
No bpy here: the Blender layer reads and writes the arrays, this module is plain numpy.
"""

from dataclasses import dataclass, field

import numpy as np

from .errors import Cancelled  # noqa: F401 (raised from a stage callback; was defined here)
from .progress import Stopwatch
from .segmentation import Segmenter


@dataclass
class PolygonMesh:
    """V: #V by 3 positions. triangles: #T by 3 vertex indices. triangle_polygon: #T, the
    polygon each triangle comes from. loop_vertex, loop_polygon: per polygon corner, its vertex
    and polygon (for vertex areas). edges: #E by 2, the editor's edges (loose ones included)."""

    V: np.ndarray
    triangles: np.ndarray
    triangle_polygon: np.ndarray
    num_polygons: int
    loop_vertex: np.ndarray
    loop_polygon: np.ndarray
    edges: np.ndarray


@dataclass
class PolygonSegmentation:
    """polygon_labels (#P), vertex_labels (#V, every vertex labelled), boundary_edges (#E bool:
    an edge between polygons of two segments), num_segments, loose_vertices (their indices),
    warnings, seconds per stage, the interest threshold of the level kept and how many boundary
    loops were added from other levels."""

    polygon_labels: np.ndarray
    vertex_labels: np.ndarray
    boundary_edges: np.ndarray
    num_segments: int
    loose_vertices: np.ndarray
    warnings: list = field(default_factory=list)
    seconds: dict = field(default_factory=dict)
    threshold: float = 0.0
    added_loops: int = 0


def segment_polygon_mesh(mesh, model=None, user_edge_regions=(), on_stage=None, progress=None,
                         **options):
    """Segment `mesh` (PolygonMesh). user_edge_regions: lists of indices into mesh.edges, each a
    user interest region (the paintbrush); edges in no polygon are dropped with a warning.
    on_stage(name) is called before each stage and may raise Cancelled; progress (a
    segmentation.Progress) reports within the native stages and cancels them.
    Raises ValueError for a mesh the core refuses (the message is the core's)."""
    stage = on_stage or (lambda name: None)
    warnings = []
    if mesh.num_polygons == 0 or len(mesh.triangles) == 0:
        raise ValueError("the mesh has no faces to segment")
    compact = compact_triangles(mesh)
    V, F = compact.V, compact.F

    regions = []
    face_edges = _polygon_edge_mask(mesh)
    for region in user_edge_regions:
        region = np.asarray(region, dtype=np.int64)
        kept = region[face_edges[region]]
        if len(kept) < len(region):
            warnings.append(f"{len(region) - len(kept)} interest edge(s) in no face were ignored")
        if len(kept):
            regions.append(compact.index[mesh.edges[kept]])

    stage("features")
    segmenter = Segmenter(V, F, model=model, progress=progress)
    stage("segmentation")
    result = segmenter.segment(user_edges=regions, progress=progress, **options)
    warnings += list(result.warnings)

    stage("mapping")
    timer = Stopwatch()
    areas = triangle_areas(V, F)
    polygon_labels = polygon_labels_by_area(mesh, result.face_labels, areas)
    polygon_labels, num_segments = _close_up_labels(polygon_labels)
    polygon_areas = np.bincount(mesh.triangle_polygon, weights=areas, minlength=mesh.num_polygons)
    vertex_labels = _vertex_labels(mesh, polygon_labels, polygon_areas, num_segments)
    loose = np.flatnonzero(vertex_labels < 0)
    if len(loose):
        vertex_labels[loose] = vertex_labels[nearest_vertices(mesh.V, loose, compact.used)]
        warnings.append(f"{len(loose)} loose vertex(es) in no face joined the nearest segment")
    boundary = boundary_edge_mask(mesh, polygon_labels)
    seconds = dict(result.seconds, mapping=timer.seconds())
    return PolygonSegmentation(polygon_labels, vertex_labels, boundary, num_segments, loose,
                               warnings, seconds, result.threshold, result.added_loops)


@dataclass
class CompactTriangles:
    """The triangles of a PolygonMesh on the vertices they use (what the core takes: it refuses
    unused vertices). used: ascending indices into mesh.V; index (#V): a vertex's row in V, -1
    for a loose one; V = mesh.V[used]; F: the triangles as int32 rows of V."""

    used: np.ndarray
    index: np.ndarray
    V: np.ndarray
    F: np.ndarray

    @property
    def loose(self):
        """Indices into mesh.V of the vertices in no triangle."""
        return np.flatnonzero(self.index < 0)


def compact_triangles(mesh):
    """The one vertex compaction of the add-on (Segment and Extract Skeleton both use it)."""
    used = np.unique(mesh.triangles)
    index = np.full(len(mesh.V), -1, dtype=np.int64)
    index[used] = np.arange(len(used))
    return CompactTriangles(used, index, mesh.V[used], index[mesh.triangles].astype(np.int32))


def triangle_areas(V, F):
    return 0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1)


def boundary_edge_mask(mesh, polygon_labels):
    """#E bool: edges whose polygons carry more than one label. An edge belongs to a polygon
    when both its vertices are consecutive corners of it; found through the triangles, whose
    edges include every polygon edge."""
    keys, edge_label_min, edge_label_max = _edge_label_range(mesh, polygon_labels)
    edge_keys = _edge_keys(mesh.edges, len(mesh.V))
    at = np.searchsorted(keys, edge_keys)
    at = np.minimum(at, max(len(keys) - 1, 0))
    found = (keys[at] == edge_keys) if len(keys) else np.zeros(len(edge_keys), dtype=bool)
    return found & (edge_label_min[at] != edge_label_max[at])


def _edge_keys(pairs, num_vertices):
    pairs = np.sort(np.asarray(pairs, dtype=np.int64).reshape(-1, 2), axis=1)
    return pairs[:, 0] * num_vertices + pairs[:, 1]


def _triangle_edge_keys(mesh):
    T = mesh.triangles.astype(np.int64)
    pairs = np.concatenate([T[:, [0, 1]], T[:, [1, 2]], T[:, [2, 0]]])
    owner = np.tile(mesh.triangle_polygon, 3)
    return _edge_keys(pairs, len(mesh.V)), owner


def _edge_label_range(mesh, polygon_labels):
    keys, owner = _triangle_edge_keys(mesh)
    labels = polygon_labels[owner]
    unique, inverse = np.unique(keys, return_inverse=True)
    low = np.full(len(unique), np.iinfo(np.int64).max)
    high = np.full(len(unique), np.iinfo(np.int64).min)
    np.minimum.at(low, inverse, labels)
    np.maximum.at(high, inverse, labels)
    return unique, low, high


def _polygon_edge_mask(mesh):
    """#E bool: edges that are a side of some polygon (not loose)."""
    keys, _ = _triangle_edge_keys(mesh)
    return np.isin(_edge_keys(mesh.edges, len(mesh.V)), keys)


def polygon_labels_by_area(mesh, triangle_labels, areas):
    """(#P) int64: per polygon of `mesh`, the label of its triangles' largest area (ties: the
    lower label); triangle_labels and areas are per row of mesh.triangles."""
    triangle_labels = np.asarray(triangle_labels, dtype=np.int64)
    triangle_polygon, num_polygons = mesh.triangle_polygon, mesh.num_polygons
    num_labels = int(triangle_labels.max()) + 1
    key = triangle_polygon.astype(np.int64) * num_labels + triangle_labels
    unique, inverse = np.unique(key, return_inverse=True)
    area = np.bincount(inverse, weights=areas)
    polygon, label = np.divmod(unique, num_labels)
    # Per polygon the label of largest area; a degenerate (zero-area) polygon still gets one.
    order = np.lexsort((label, -area, polygon))
    first = np.ones(len(order), dtype=bool)
    first[1:] = polygon[order][1:] != polygon[order][:-1]
    out = np.full(num_polygons, -1, dtype=np.int64)
    out[polygon[order][first]] = label[order][first]
    return out


def _close_up_labels(labels):
    unique, inverse = np.unique(labels, return_inverse=True)
    return inverse.astype(np.int32), len(unique)


def _vertex_labels(mesh, polygon_labels, polygon_areas, num_segments):
    out = np.full(len(mesh.V), -1, dtype=np.int32)
    if len(mesh.loop_vertex) == 0:
        return out
    key = mesh.loop_vertex.astype(np.int64) * num_segments + polygon_labels[mesh.loop_polygon]
    unique, inverse = np.unique(key, return_inverse=True)
    # A tiny floor keeps vertices of zero-area polygons labelled.
    area = np.bincount(inverse, weights=polygon_areas[mesh.loop_polygon] + 1e-300)
    vertex, label = np.divmod(unique, num_segments)
    order = np.lexsort((label, -area, vertex))
    first = np.ones(len(order), dtype=bool)
    first[1:] = vertex[order][1:] != vertex[order][:-1]
    out[vertex[order][first]] = label[order][first]
    return out


def connected_components(nodes, links):
    """{node: component} over `nodes` (integers) joined by `links` (pairs of them), each
    component named by its smallest node (union-find)."""
    parent = {int(n): int(n) for n in nodes}

    def find(n):
        while parent[n] != n:
            parent[n] = parent[parent[n]]
            n = parent[n]
        return n

    for a, b in links:
        ra, rb = find(int(a)), find(int(b))
        if ra != rb:
            parent[max(ra, rb)] = min(ra, rb)
    return {n: find(n) for n in parent}


def nearest_vertices(V, queries, candidates):
    """Index (into V) of the nearest candidate vertex for each query vertex (brute force: loose
    vertices are few; chunks keep the distance matrix near 16 M entries)."""
    out = np.empty(len(queries), dtype=np.int64)
    C = V[candidates]
    chunk = max(1, 16_000_000 // max(len(C), 1))
    for start in range(0, len(queries), chunk):
        Q = V[queries[start:start + chunk]]
        d = ((Q[:, None, :] - C[None, :, :]) ** 2).sum(axis=2)
        out[start:start + chunk] = candidates[np.argmin(d, axis=1)]
    return out
