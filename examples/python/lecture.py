# %% [markdown]
# # polyshade in a notebook: the local illumination model
#
# polyshade renders meshes on the CPU exactly as OpenGL's fixed-function lighting
# does, without a GPU or a display. Each render is a numpy array `(h, w, 4)` that
# Jupyter shows as an image. This notebook is kept as `lecture.py` beside it (the
# same cells); CI runs the script.

# %%
import os
import sys

import numpy as np

import polyshade
from polyshade import brdf

OUT = sys.argv[1] if len(sys.argv) > 1 and not sys.argv[1].startswith("-") else "target/python-examples"
os.makedirs(OUT, exist_ok=True)

# %% [markdown]
# ## The terms of the lighting equation
#
# OpenGL's color is emission + global ambient + the sum over lights of ambient,
# diffuse `kd (n.l)` and specular `ks (n.h)^s` terms. The `terms` figure renders a
# sphere with each term alone, then all of them.

# %%
terms = polyshade.figure("terms")
terms.save(os.path.join(OUT, "terms.png"))
terms

# %% [markdown]
# ## Shading modes
#
# The same coarse sphere, lit per face (flat), at the provoking vertex (GL_FLAT), at
# the vertices with colors interpolated (Gouraud) and per pixel (Phong).

# %%
sphere = polyshade.Mesh.generate("uv_sphere", slices=12, stacks=6)
modes = ["flat", "flat_gl", "gouraud", "phong"]
row = np.hstack([polyshade.render(sphere, size=(240, 240), shading=m, background=(1, 1, 1)) for m in modes])
shading = row.view(polyshade.Image)
shading.save(os.path.join(OUT, "shading.png"))
shading

# %% [markdown]
# ## Specular lobes
#
# The BRDFs over numpy arrays: for a light 45 degrees from the normal, the Phong lobe
# `(r.v)^s` and the Blinn-Phong lobe `(n.h)^s` in the plane of incidence, for a few
# exponents (matplotlib, if it is installed).

# %%
theta = np.linspace(-90, 90, 721)  # the viewer's angle from the normal, degrees
light = brdf.direction(45, 180)
lobes = {}
for s in (5, 20, 100):
    lobes[f"phong s={s}"] = brdf.phong(light, brdf.direction(theta), shininess=s)[:, 0]
    lobes[f"blinn s={s}"] = brdf.blinn_phong(light, brdf.direction(theta), shininess=s)[:, 0]
try:
    import matplotlib

    if "ipykernel" not in sys.modules:
        matplotlib.use("Agg")  # a script: draw into the file, open no window
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(7, 4.2))
    ax = fig.add_subplot(projection="polar")
    ax.set_title("f(l, v) in the plane of incidence, light 45 degrees left of the normal", fontsize=9)
    for label, f in lobes.items():
        ax.plot(np.radians(theta), f, label=label, linestyle="-" if label.startswith("phong") else "--")
    ax.set_thetamin(-90)
    ax.set_thetamax(90)
    ax.set_theta_zero_location("N")
    ax.set_theta_direction(-1)  # the viewer's angle grows to the right
    ax.legend(loc="upper left", bbox_to_anchor=(0.95, 1.0), fontsize=7)
    fig.savefig(os.path.join(OUT, "lobes.png"), dpi=100)
except ImportError:
    print("matplotlib is not installed: the lobes are in `lobes`, not plotted")
peak = {k: float(theta[np.argmax(f)]) for k, f in lobes.items()}
peak

# %% [markdown]
# ## A turntable
#
# A torus, tilted with numpy (its vertices and normals rotated 60 degrees about x:
# any arrays render), in gold, turned about the vertical axis: each frame a render
# from another azimuth (`Orbit`), laid out as a strip.

# %%
torus = polyshade.Mesh.generate(
    "torus", major_radius=1.0, minor_radius=0.4, major_segments=48, minor_segments=24
)
c, s = np.cos(np.radians(60)), np.sin(np.radians(60))
tilt = np.array([[1, 0, 0], [0, c, -s], [0, s, c]], dtype=np.float32)
tilted = polyshade.Mesh(torus.vertices @ tilt.T, torus.faces, torus.normals @ tilt.T)
frames = [
    polyshade.render(tilted, size=(160, 120), material="gold", camera=polyshade.Orbit(azimuth=a, elevation=20))
    for a in range(0, 360, 45)
]
turntable = np.hstack(frames).view(polyshade.Image)
turntable.save(os.path.join(OUT, "turntable.png"))
turntable
