"""The add-on without its compiled module (another platform or Python, a missing library):
the preferences and the panel say what is wrong and what it needs, and every operator's poll
refuses with that message, instead of enabling ending in a traceback. Imports only bpy (the
rest of meshseg.blender needs meshseg._native)."""

import glob
import os
import platform
import re
import sys
import textwrap

import bpy

# What the release is built for, when the package holds no compiled module to read it from.
NEEDED_PYTHON = "CPython 3.11"
NEEDED_PLATFORM = "Linux x86-64 (glibc)"
PYTHON_311_BLENDERS = "Official Blender 4.1 to 4.5 and Debian 12's Blender 3.4 run CPython 3.11"
PACKAGE_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# (bl_idname, bl_label) of every operator of operators.py; a test checks they agree.
OPERATORS = (
    ("meshseg.segment", "Segment Mesh"),
    ("meshseg.extract_skeleton", "Extract Skeleton"),
    ("meshseg.clear_segmentation", "Remove Segmentation"),
    ("meshseg.add_interest_edges", "Add Interest Edges"),
    ("meshseg.clear_interest_edges", "Clear Interest Edges"),
    ("meshseg.merge_segments", "Merge Segments"),
    ("meshseg.split_segment", "Split Segment"),
    ("meshseg.refit_rig", "Refit Rig"),
)


def _describe(python, machine, system, glibc=None):
    machine = {"x86_64": "x86-64", "aarch64": "ARM64"}.get(machine, machine)
    return (f"CPython {python[0]}.{python[1:]} on {system.capitalize()} {machine}"
            + (f" (glibc {glibc}+)" if glibc else ""))


def _built_for():
    """'CPython 3.11 on Linux x86-64' from the compiled module's file name
    (_native.cpython-311-x86_64-linux-gnu.so), in the 4.2+ extension (whose _native.py imports
    the module of the wheel it carries) from the wheel's tags
    (meshseg-0.1.0-cp311-cp311-manylinux_2_35_x86_64.whl); the release's target when there is
    neither."""
    for path in glob.glob(os.path.join(PACKAGE_DIR, "_native*")):
        match = re.match(r"_native\.cpython-(\d)(\d+)-([a-z0-9_]+)-([a-z]+)", os.path.basename(path))
        if match:
            return _describe(match.group(1) + match.group(2), *match.groups()[2:])
    for path in sorted(glob.glob(os.path.join(PACKAGE_DIR, "wheels", "meshseg-*.whl"))):
        match = re.search(r"-cp(\d+)-[^-]+-(many)?(linux)_(?:(\d+)_(\d+)_)?([a-z0-9_]+)\.whl$",
                          os.path.basename(path))
        if match:
            python, _, system, major, minor, machine = match.groups()
            return _describe(python, machine, system, f"{major}.{minor}" if major else None)
    return f"{NEEDED_PYTHON} on {NEEDED_PLATFORM}"


def _this_blender():
    version = sys.version_info
    return (f"this is Blender {bpy.app.version_string}, {platform.python_implementation()} "
            f"{version.major}.{version.minor} on {platform.system()} {platform.machine()}")


def _has_module():
    return bool(glob.glob(os.path.join(PACKAGE_DIR, "_native*")))


def short_error(error, limit=90):
    """The import error without directories (Blender cuts a poll message at 255 characters)."""
    if not _has_module():
        return "the add-on has no _native module"
    text = re.sub(r"(/|[A-Za-z]:\\)[^\s:'\"]*[/\\]", "", error).removeprefix("ImportError: ")
    return text if len(text) <= limit else text[:limit - 3] + "..."


def _hint(error):
    library = re.search(r"(lib[\w.+-]+\.so[\w.]*): cannot open shared object file", error)
    if library:
        return (f"A library the module links to is missing: {library.group(1)}. Install it "
                f"(on Debian 12: apt install libopenmesh1 libembree3-3 libtbb12) or use the "
                f"self-contained release package")
    if not _has_module():
        return (f"There is no compiled module in {PACKAGE_DIR}: build it (./scripts/setup.sh) "
                f"or install a release package")
    return "Install the meshseg package built for this Blender, or use a Blender that matches"


def problem_lines(error, full=True):
    """What the preferences (the full error) and the panel (without directories) show, as
    sentences."""
    shown = error if full and _has_module() else short_error(error, limit=200)
    return [f"meshseg cannot run: its compiled module did not load ({shown})",
            f"It needs {_built_for()}; {_this_blender()}. ({PYTHON_311_BLENDERS})",
            _hint(error)]


def poll_message(error):
    """One line, the needs first: Blender keeps only the first 255 characters."""
    version = sys.version_info
    return (f"meshseg needs {_built_for()} (this: Blender {bpy.app.version_string}, Python "
            f"{version.major}.{version.minor}, {platform.system()} {platform.machine()}); its "
            f"compiled module did not load: {short_error(error)}")


def draw_problem(layout, context, error, full=True):
    """The problem as labels, cut into lines that fit the region (a label does not wrap)."""
    region = getattr(context, "region", None)
    scale = context.preferences.view.ui_scale
    width = max(20, int(((region.width if region else 400) - 50) / (7.5 * scale)))
    column = layout.column(align=True)
    for k, sentence in enumerate(problem_lines(error, full)):
        for n, line in enumerate(textwrap.wrap(sentence, width, break_long_words=True)):
            column.label(text=line, icon='ERROR' if k == 0 and n == 0 else 'BLANK1')


def classes(error):
    """The classes to register instead of the add-on's own, all carrying `error`."""
    message = poll_message(error)

    def poll(cls, context):
        if hasattr(cls, "poll_message_set"):  # Blender 3.0+
            cls.poll_message_set(message)
        return False

    def execute(self, context):  # poll refuses first; a direct call still reports
        self.report({'ERROR'}, message)
        return {'CANCELLED'}

    operators = []
    for idname, label in OPERATORS:
        name = "MESHSEG_OT_" + idname.split(".")[1]
        operators.append(type(name, (bpy.types.Operator,), {
            "bl_idname": idname, "bl_label": label,
            "bl_description": f"Unavailable: {message}",
            "poll": classmethod(poll), "execute": execute}))

    class MESHSEG_PT_main(bpy.types.Panel):
        bl_space_type = 'VIEW_3D'
        bl_region_type = 'UI'
        bl_category = "meshseg"
        bl_label = "meshseg"

        def draw(self, context):
            draw_problem(self.layout, context, error, full=False)

    return (*operators, MESHSEG_PT_main)
