"""MuJoCo worlds built from a site, the world process, rendering.

`World` (world.py) is one site's physics; `WorldServer` (server.py) puts it on zenoh under
NS/sim/...; `fleet_cli.sitefiles.load_site` reads the example sites of deploy/sites. Importing the package
does not load MuJoCo; it only picks the offscreen GL backend (EGL unless MUJOCO_GL says
otherwise), which MuJoCo reads once, when it is first imported.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
if os.environ["MUJOCO_GL"] == "egl":
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
