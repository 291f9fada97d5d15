"""Offscreen RGB cameras of the cell (the wrist camera, and views for figures).

One GL context per camera, bound before every frame (4 µs; another context may have been
bound or freed since). On a CPU (Mesa llvmpipe) what costs is clearing the offscreen buffer
and the vertex work, so each camera's buffer is exactly its image size and small images use
coarse tessellation. Creating a camera takes about 0.1 s: make one per process, not per
episode. Set MUJOCO_GL=egl before mujoco is imported for headless use.
"""

from __future__ import annotations

import os

import mujoco
import numpy as np

from tfs_cli.sim.cell import Cell

SMALL_IMAGE = 160    # px; images up to this size use coarse tessellation of capsules and spheres

# llvmpipe rasterises in the calling thread: for 96 x 96 images its worker threads cost more in
# hand-offs than they save (−10% per frame on 2 cores, the image unchanged; 640 x 480 views +8%).
# Read when the first GL context of the process is made; a value set by the user is kept.
os.environ.setdefault("LP_NUM_THREADS", "0")


class Camera:
    """Renders one named camera of `cell` to uint8 (height, width, 3); the skybox costs about 10%."""

    def __init__(self, cell: Cell, width: int, height: int, camera: str = "gripper/wrist", skybox: bool = False):
        self.width, self.height, self.name, self.skybox = width, height, camera, skybox
        self.option = mujoco.MjvOption()
        self.rect = mujoco.MjrRect(0, 0, width, height)
        self.gl = mujoco.GLContext(width, height)
        self.gl.make_current()
        self._buffer = np.empty((height, width, 3), dtype=np.uint8)
        self.context = None
        self._signature: tuple | None = None
        self.use(cell)

    def use(self, cell: Cell) -> None:
        """Render `cell` from now on. The GL resources are kept when its model has the same
        meshes and textures as the last one (e.g. the next episode of a task), else rebuilt."""
        model = cell.model
        self.cell = cell
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self.camera.fixedcamid = model.camera(self.name).id
        self.scene = mujoco.MjvScene(model, maxgeom=2000)
        self.scene.flags[mujoco.mjtRndFlag.mjRND_SKYBOX] = self.skybox   # the wrist view rarely sees the sky
        signature = _asset_signature(model)
        if signature == self._signature:
            return
        self.gl.make_current()
        if self.context is not None:
            self.context.free()
        # Size the offscreen buffer to this camera (clearing a larger one costs more than the frame)
        # and tessellate round geoms coarsely for small images (vertex work is on the CPU).
        glob, quality = model.vis.global_, model.vis.quality
        saved = glob.offwidth, glob.offheight, quality.numslices, quality.numstacks
        glob.offwidth, glob.offheight = self.width, self.height
        if max(self.width, self.height) <= SMALL_IMAGE:
            quality.numslices, quality.numstacks = 8, 4
        try:
            self.context = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_100)
        finally:
            glob.offwidth, glob.offheight, quality.numslices, quality.numstacks = saved
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self.context)
        self._signature = signature

    def render(self) -> np.ndarray:
        """The current view, a new uint8 array (height, width, 3), row 0 at the top."""
        self.gl.make_current()
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self.context)
        m, d = self.cell.model, self.cell.data
        mujoco.mjv_updateScene(m, d, self.option, None, self.camera, mujoco.mjtCatBit.mjCAT_ALL, self.scene)
        mujoco.mjr_render(self.rect, self.scene, self.context)
        mujoco.mjr_readPixels(self._buffer, None, self.rect, self.context)
        return self._buffer[::-1].copy()

    def close(self) -> None:
        self.context.free()
        self.gl.free()


def _asset_signature(model: mujoco.MjModel) -> tuple:
    """What an MjrContext uploads from a model: meshes, textures, height fields, skins, flexes."""
    return (model.nmesh, tuple(model.mesh_vertnum), tuple(model.mesh_facenum), model.ntex,
            tuple(model.tex_width), tuple(model.tex_height), model.nhfield, model.nskin, model.nflex,
            tuple(model.flex_vertnum))
