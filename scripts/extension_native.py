"""meshseg._native in the Blender extension (copied there as meshseg/_native.py by
scripts/package_addon.sh; not used anywhere else).

The extension carries no compiled code of its own: Blender 4.2+ installs the self-contained
meshseg wheel listed in blender_manifest.toml into its extensions' site-packages, where the
wheel's top-level package meshseg holds the module. This file makes the extension's package
(bl_ext.REPO.meshseg) use that very module object, so `from . import _native` works unchanged
and the binary is loaded once."""

import importlib
import sys

if __package__ == "meshseg":
    # Only reached from a legacy add-on install of the extension zip, whose package would
    # import itself here.
    raise ImportError("meshseg: this zip is the Blender 4.2+ extension; its compiled module "
                      "comes from wheels/, which only Blender 4.2+ installs (Install from Disk). "
                      "For older Blender use the legacy zip (meshseg-VERSION-legacy.zip)")
try:
    sys.modules[__name__] = importlib.import_module("meshseg._native")
except ImportError as error:
    raise ImportError(f"meshseg: the compiled module from the extension's wheel does not load "
                      f"({error}); it is built for Linux x86-64 and Python 3.11 (Blender "
                      f"4.2 to 4.5); this is {sys.platform}, Python "
                      f"{sys.version_info[0]}.{sys.version_info[1]}") from error
