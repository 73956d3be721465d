"""MuJoCo worlds built from a site, the world process, rendering.

`World` (world.py) is one site's physics; `WorldServer` (server.py) puts it on zenoh under
NS/sim/...; `sitefile.load_site` reads the example sites of deploy/sites. Imports stay lazy so
that `import sim_world` does not load MuJoCo.
"""
