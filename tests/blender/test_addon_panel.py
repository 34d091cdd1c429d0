"""The sidebar panel and the tooltips, headless: each panel's draw() runs on a layout that
records what it would show (background Blender draws no UI). The Frames fields show the
scene's range when Scene Range is on, Last Result shows a skeleton result, the modal worker's
progress reaches the panel, every property has a tooltip with its unit and the library's help."""

import bpy
import pytest

from addon_helpers import addon_names, open_sample

pytestmark = pytest.mark.usefixtures("meshseg_addon")


class RecordingLayout:
    """Enough of UILayout for our panels: containers nest, prop/label/operator are recorded
    with whether they would be enabled (every enclosing container's `enabled`)."""

    def __init__(self, parent=None, heading=""):
        self.parent = parent
        self.heading = heading
        self.enabled = True
        self.items = [] if parent is None else parent.items

    def _child(self, heading=""):
        return RecordingLayout(self, heading)

    def column(self, align=False, heading=""):
        return self._child(heading)

    def row(self, align=False, heading=""):
        return self._child(heading)

    def box(self):
        return self._child()

    def is_enabled(self):
        return self.enabled and (self.parent is None or self.parent.is_enabled())

    def prop(self, data, name, text=None, **_):
        self.items.append(("prop", data, name, text, self.is_enabled(), self.heading))

    def label(self, text="", icon='NONE'):
        self.items.append(("label", None, None, text, self.is_enabled(), self.heading))

    def operator(self, idname, text=None, icon='NONE'):
        self.items.append(("operator", None, idname, text, self.is_enabled(), self.heading))
        return type("OperatorProperties", (), {})()


def draw(panel_name, context=None):
    layout = RecordingLayout()
    panel = type("Panel", (), {"layout": layout})()
    getattr(bpy.types, panel_name).draw(panel, context or bpy.context)
    return layout.items


def props(items, name):
    return [item for item in items if item[0] == "prop" and item[2] == name]


def labels(items):
    return [item[3] for item in items if item[0] == "label"]


def test_frames_fields_show_the_scene_range_when_it_is_used():
    open_sample("bending_tube")
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = 5, 17
    settings = scene.meshseg
    settings.use_scene_range = True
    items = draw("MESHSEG_PT_skeleton")
    (start,), (end,) = props(items, "frame_start"), props(items, "frame_end")
    # The scene's own properties, greyed: what Extract Skeleton will fit.
    assert start[1] == scene and end[1] == scene and not start[4] and not end[4]
    assert (getattr(start[1], start[2]), getattr(end[1], end[2])) == (5, 17)
    assert settings.frame_range(scene) == (5, 17)

    settings.use_scene_range = False
    settings.frame_start, settings.frame_end = 2, 9
    items = draw("MESHSEG_PT_skeleton")
    (start,), (end,) = props(items, "frame_start"), props(items, "frame_end")
    assert start[1] == settings and end[1] == settings and start[4] and end[4]
    assert settings.frame_range(scene) == (2, 9)


def test_threshold_row_has_short_labels():
    open_sample("bending_tube")
    settings = bpy.context.scene.meshseg
    settings.auto_threshold = True
    items = draw("MESHSEG_PT_skeleton")
    (auto,), (value,) = props(items, "auto_threshold"), props(items, "skeleton_threshold")
    assert auto[3] == "Auto" and auto[5] == "Threshold" and value[3] == "" and not value[4]
    settings.auto_threshold = False
    (value,) = props(draw("MESHSEG_PT_skeleton"), "skeleton_threshold")
    assert value[4]


def test_last_result_shows_a_skeleton_and_a_segmentation():
    obj = open_sample("bending_tube")
    assert labels(draw("MESHSEG_PT_result")) == ["No result yet"]
    summary = obj.meshseg_result
    summary.has_skeleton, summary.skeleton_segments, summary.num_bones = True, 14, 14
    summary.articulated = True
    shown = labels(draw("MESHSEG_PT_result"))
    assert "Segments 14, bones 14" in shown
    assert not any("Not segmented" in text or "No result" in text for text in shown)
    assert "Segmentation" not in shown
    summary.has_segmentation, summary.num_segments = True, 3
    shown = labels(draw("MESHSEG_PT_result"))
    assert "Segmentation" in shown and "Segments 3" in shown and "Skeleton" in shown


def test_skeleton_run_fills_the_skeleton_fields_only():
    from skeleton_helpers import extract

    obj = open_sample("bending_tube")
    assert extract() == {'FINISHED'}
    summary = obj.meshseg_result
    assert summary.has_skeleton and not summary.has_segmentation
    # A bone per segment and the non-deforming root.
    assert summary.skeleton_segments + 1 == summary.num_bones > 2 and summary.num_segments == 0
    copy = bpy.data.objects["tube_rigged"]
    assert copy.meshseg_result.skeleton_segments == summary.skeleton_segments
    assert f"Segments {summary.skeleton_segments}, bones {summary.num_bones}" in \
        labels(draw("MESHSEG_PT_result"))


def test_worker_progress_reaches_the_panel():
    worker = addon_names("meshseg.blender", "worker")

    open_sample("bending_tube")
    progress = bpy.context.window_manager.meshseg_progress
    assert not progress.running
    assert props(draw("MESHSEG_PT_main"), "fraction") == []
    worker._set_panel_progress(bpy.context, True, 0.4, "features of 'tube'", "Segmentation")
    items = draw("MESHSEG_PT_main")
    (bar,) = props(items, "fraction")
    assert bar[1] == progress and not bar[4] and progress.fraction == pytest.approx(0.4)
    assert bar[3] == "features of 'tube'" and "Segmentation, Esc cancels" in labels(items)
    worker._set_panel_progress(bpy.context, False, 0.0, "", "")
    assert props(draw("MESHSEG_PT_main"), "fraction") == []


def _descriptions(type_name):
    """{property: tooltip} of one of our property groups or operators."""
    properties = addon_names("meshseg.blender", "properties")

    if type_name.startswith("MESHSEG_OT_"):
        operator = getattr(bpy.ops.meshseg, type_name[len("MESHSEG_OT_"):])
        rna = operator.get_rna_type()
    else:
        rna = getattr(properties, type_name).bl_rna
    return {p.identifier: p.description for p in rna.properties if p.identifier != "rna_type"}


@pytest.mark.parametrize("type_name", ["MESHSEG_PG_settings", "MESHSEG_PG_result", "MESHSEG_PG_progress",
                                       "MESHSEG_OT_segment", "MESHSEG_OT_extract_skeleton"])
def test_every_property_has_a_tooltip(type_name):
    descriptions = _descriptions(type_name)
    assert descriptions
    missing = [name for name, text in descriptions.items() if len(text) < 20]
    assert not missing, missing


def test_tooltips_give_units_and_the_library_help():
    animation, segmentation = addon_names("meshseg", "animation", "segmentation")

    settings = _descriptions("MESHSEG_PG_settings")
    for name in ("snake_alpha", "snake_beta", "blend_width", "rigid_tolerance", "threshold",
                 "skeleton_threshold"):
        assert "Unit:" in settings[name] and "Raising it" in settings[name], name
    assert "bounding-box diagonal" in settings["blend_width"]
    assert "bounding-box diagonal" in settings["rigid_tolerance"]
    # The operators show the same text as the panel (one declaration).
    assert _descriptions("MESHSEG_OT_segment")["snake_alpha"] == settings["snake_alpha"]
    assert _descriptions("MESHSEG_OT_extract_skeleton")["blend_width"] == settings["blend_width"]
    mapped = {"threshold": "threshold", "snake_alpha": "snake_alpha", "snake_beta": "snake_beta",
              "refine_weights": "refine_weights", "blend_width": "blend_width",
              "rigid_tolerance": "rigid_tolerance", "skeleton_threshold": "threshold",
              "root_bone": "root_bone"}
    library = {**segmentation.segmentation_option_help(), **animation.skeleton_option_help()}
    for prop, option in mapped.items():
        first = library[option].rstrip(". ")
        assert settings[prop].lower().startswith(first.lower()), (prop, settings[prop], first)
