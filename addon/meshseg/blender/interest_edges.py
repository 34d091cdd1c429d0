"""User interest regions (the thesis' paintbrush) on a mesh, in Object or Edit Mode: how many
there are, adding the selected edges as one, clearing them. The operators and the panel use
these; in Edit Mode the BMesh is the truth (its int edge layer is the INT edge attribute)."""

import bmesh

from . import mesh_io


def region_count(context, mesh):
    """How many interest regions the mesh has (Edit Mode included)."""
    if context.mode == 'EDIT_MESH':
        bm = bmesh.from_edit_mesh(mesh)
        layer = bm.edges.layers.int.get(mesh_io.INTEREST_ATTRIBUTE)
        return 0 if layer is None else len({e[layer] for e in bm.edges} - {0})
    return len(mesh_io.read_interest_regions(mesh))


def add_selected(context, mesh):
    """Make the selected edges a new region. Returns (edge count, region number); (0, 0) when
    no edge is selected (nothing is written then)."""
    if context.mode == 'EDIT_MESH':
        return _add_in_edit_mode(mesh)
    selected = mesh_io.selected_edges(mesh)
    if not selected.any():
        return 0, 0
    return int(selected.sum()), mesh_io.add_interest_region(mesh, selected)


def _add_in_edit_mode(mesh):
    bm = bmesh.from_edit_mesh(mesh)
    if not any(e.select for e in bm.edges):
        return 0, 0
    layers = bm.edges.layers.int
    # A new layer reallocates the edges: collect them only after it exists.
    layer = layers.get(mesh_io.INTEREST_ATTRIBUTE) or layers.new(mesh_io.INTEREST_ATTRIBUTE)
    selected = [e for e in bm.edges if e.select]
    number = max((e[layer] for e in bm.edges), default=0) + 1
    for edge in selected:
        edge[layer] = number
    bmesh.update_edit_mesh(mesh, loop_triangles=False, destructive=False)
    return len(selected), number


def clear(context, mesh):
    """Remove every region; False when the mesh had none."""
    if context.mode == 'EDIT_MESH':
        bm = bmesh.from_edit_mesh(mesh)
        layer = bm.edges.layers.int.get(mesh_io.INTEREST_ATTRIBUTE)
        if layer is None:
            return False
        bm.edges.layers.int.remove(layer)
        bmesh.update_edit_mesh(mesh, loop_triangles=False, destructive=False)
        return True
    found = mesh.attributes.get(mesh_io.INTEREST_ATTRIBUTE) is not None
    mesh_io.remove_attribute(mesh, mesh_io.INTEREST_ATTRIBUTE)
    return found
