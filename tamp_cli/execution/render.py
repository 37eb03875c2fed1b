"""Pictures of the execution world: a PNG snapshot and a GIF recorder, both with PyBullet's TinyRenderer.

TinyRenderer is PyBullet's CPU rasterizer; it works in DIRECT mode without a display or OpenGL.
The default camera looks at the scene from the front-side (from +x and -y of the robot, slightly
above the table, like Fig. 2 of the source paper) and frames every body except the floor.
Every file is written atomically (:mod:`tamp_cli.atomic`).
"""

from __future__ import annotations

import importlib.util
import logging
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pybullet
from numpy.typing import NDArray

from tamp_cli.atomic import write_with
from tamp_cli.errors import InputError, OutputError
from tamp_cli.world.world import FLOOR_NAME, World

log = logging.getLogger(__name__)

Image = NDArray[np.uint8]


@dataclass(frozen=True)
class Camera:
    """A perspective camera orbiting a target point.

    Attributes:
        target_m: the point looked at [m].
        distance_m: eye distance from the target [m].
        yaw_deg: eye azimuth about world z, measured from +x [deg] (-35 = in front, to the right).
        pitch_deg: eye elevation above the horizontal [deg].
        fov_deg: vertical field of view [deg].
    """

    target_m: tuple[float, float, float] = (0.4, 0.0, 0.7)
    distance_m: float = 2.0
    yaw_deg: float = -35.0
    pitch_deg: float = 30.0
    fov_deg: float = 45.0

    @classmethod
    def framing(cls, world: World, *, yaw_deg: float = -35.0, pitch_deg: float = 30.0, fov_deg: float = 45.0) -> Camera:
        """A camera that sees the robot and every body but the floor, from the robot's mount upwards.

        Parts below the robot's base (table legs, for a robot mounted on the table) are not framed.
        """
        c = world.client
        bodies = [world.robot] + [world.body_id(n) for n in world.body_names if n != FLOOR_NAME]
        los, his = [], []
        for body in bodies:
            for link in range(-1, pybullet.getNumJoints(body, physicsClientId=c)):
                lo, hi = pybullet.getAABB(body, link, physicsClientId=c)
                los.append(lo)
                his.append(hi)
        lo_all, hi_all = np.min(np.array(los), axis=0), np.max(np.array(his), axis=0)
        mount_z = pybullet.getAABB(world.robot, -1, physicsClientId=c)[0][2]
        lo_all[2] = max(lo_all[2], mount_z - 0.05)
        center = (lo_all + hi_all) / 2
        radius = float(np.linalg.norm(hi_all - lo_all)) / 2
        distance = 0.95 * radius / math.tan(math.radians(fov_deg) / 2)
        target = (float(center[0]), float(center[1]), float(center[2]))
        return cls(target, distance, yaw_deg, pitch_deg, fov_deg)

    def eye(self) -> tuple[float, float, float]:
        """The eye position [m]."""
        yaw, pitch = math.radians(self.yaw_deg), math.radians(self.pitch_deg)
        x, y, z = self.target_m
        d = self.distance_m
        return (
            x + d * math.cos(pitch) * math.cos(yaw),
            y + d * math.cos(pitch) * math.sin(yaw),
            z + d * math.sin(pitch),
        )


def _matrices(camera: Camera, width: int, height: int, client: int) -> tuple[list[float], list[float]]:
    view = pybullet.computeViewMatrix(camera.eye(), camera.target_m, (0.0, 0.0, 1.0), physicsClientId=client)
    proj = pybullet.computeProjectionMatrixFOV(camera.fov_deg, width / height, 0.05, 20.0, physicsClientId=client)
    return list(view), list(proj)


def project(
    world: World, camera: Camera, width: int, height: int, points_m: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Pixel coordinates (u right, v down) [px] of world points ``points_m`` (N, 3) in a picture of
    :func:`render_image` with the same camera and size; shape (N, 2), NaN for points behind the eye."""
    view, proj = _matrices(camera, width, height, world.client)
    # PyBullet's matrices are column-major OpenGL matrices.
    mvp = np.asarray(proj, dtype=float).reshape(4, 4).T @ np.asarray(view, dtype=float).reshape(4, 4).T
    pts = np.asarray(points_m, dtype=float).reshape(-1, 3)
    clip = np.hstack([pts, np.ones((len(pts), 1))]) @ mvp.T
    w = clip[:, 3]
    out = np.full((len(pts), 2), np.nan)
    front = w > 1e-9
    ndc = clip[front, :2] / w[front, None]
    out[front, 0] = (ndc[:, 0] + 1.0) / 2.0 * width
    out[front, 1] = (1.0 - ndc[:, 1]) / 2.0 * height
    return out


def body_corners(world: World, name: str) -> NDArray[np.float64]:
    """The 8 corners of a body's world axis-aligned bounding box [m], shape (8, 3)."""
    lo, hi = pybullet.getAABB(world.body_id(name), -1, physicsClientId=world.client)
    return np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])


def render_image(
    world: World, width: int = 960, height: int = 720, camera: Camera | None = None, *, shadow: bool = True
) -> Image:
    """The scene as an RGB array of shape (height, width, 3).

    Cost (2-core machine, paper scene): 0.42 s at 960x720 with shadows, 0.19 s without; 0.074 s / 0.037 s
    at 320x240.
    """
    if width < 1 or height < 1:
        raise InputError(f"image size must be positive; got {width}x{height}")
    cam = camera or Camera.framing(world)
    c = world.client
    view, proj = _matrices(cam, width, height, c)
    _, _, rgba, _, _ = pybullet.getCameraImage(
        width,
        height,
        viewMatrix=view,
        projectionMatrix=proj,
        renderer=pybullet.ER_TINY_RENDERER,
        shadow=int(shadow),
        lightDirection=(1.0, -0.6, 2.0),
        flags=pybullet.ER_NO_SEGMENTATION_MASK,
        physicsClientId=c,
    )
    return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3].copy()


def render_png(
    world: World, path: Path | str, width: int = 960, height: int = 720, camera: Camera | None = None
) -> Path:
    """Render the scene and write it as a PNG at ``path``, atomically; returns the path."""
    import imageio.v3 as iio

    image = render_image(world, width, height, camera)
    return write_with(Path(path), lambda tmp: iio.imwrite(tmp, image, extension=".png"))


#: Animation formats of ``--record``.
RECORD_FORMATS = ("gif", "mp4")
#: Frame size of a recording (width, height) [px].
RECORD_SIZE_PX = (640, 480)


def check_record_format(fmt: str) -> str:
    """``fmt`` lower-cased if it is one of :data:`RECORD_FORMATS` and can be written here.

    Raises:
        InputError: an unknown format, or ``mp4`` without the imageio-ffmpeg package.
    """
    value = fmt.strip().lower()
    if value not in RECORD_FORMATS:
        raise InputError(f"--record {fmt!r}: unknown animation format; valid: {', '.join(RECORD_FORMATS)}")
    if value == "mp4" and importlib.util.find_spec("imageio_ffmpeg") is None:
        raise InputError("--record mp4 needs the imageio-ffmpeg package: pip install 'tamp[video]', or use gif")
    return value


class Recorder:
    """Collects frames during execution and writes an animation, each frame labelled with its step.

    Pass it as ``on_frame`` to :meth:`~tamp_cli.execution.executor.PhysicsExecutor.execute`: it
    captures one frame every ``every_steps`` physics steps (default 48: 5 frames per simulated
    second at 240 Hz; a 640x480 frame costs about 2.6 times a 320x240 one). When ``max_frames`` is
    reached it drops every other frame and halves its rate, so memory stays bounded and the animation
    still spans the whole run. Set :attr:`label` to what is
    being executed (e.g. ``pick(tray1, table1, l_gripper) / approach``); frames captured while it is set
    carry it in a strip across their top.

    Args:
        world: the execution world.
        every_steps: physics steps between frames.
        width / height: frame size [px] (default :data:`RECORD_SIZE_PX`).
        time_step_s: the physics step [s], for the animation's real-time frame rate.
        max_frames: bound on kept frames (at 640x480, 300 frames hold 276 MB).
        camera: the camera (framed once on the first frame when None).
    """

    def __init__(
        self,
        world: World,
        *,
        every_steps: int = 48,
        width: int = RECORD_SIZE_PX[0],
        height: int = RECORD_SIZE_PX[1],
        time_step_s: float = 1.0 / 240.0,
        max_frames: int = 300,
        camera: Camera | None = None,
    ) -> None:
        if every_steps < 1 or max_frames < 2:
            raise InputError("`every_steps` must be >= 1 and `max_frames` >= 2")
        self.world = world
        self.every_steps = every_steps
        self.width, self.height = width, height
        self.time_step_s = time_step_s
        self.max_frames = max_frames
        self.camera = camera
        self.label = ""
        self.frames: list[Image] = []
        self.labels: list[str] = []
        self._steps: list[int] = []

    def __call__(self, step: int, sim_time_s: float) -> None:
        """The executor's frame callback: capture when ``step`` is a multiple of :attr:`every_steps`."""
        if step % self.every_steps == 0:
            self.capture(step)

    def capture(self, step: int = 0) -> None:
        """Render one frame now; ``step`` is the physics step count (frames are thinned by it)."""
        if self.camera is None:
            self.camera = Camera.framing(self.world)
        self.frames.append(render_image(self.world, self.width, self.height, self.camera, shadow=False))
        self.labels.append(self.label)
        self._steps.append(step)
        if len(self.frames) >= self.max_frames:
            self.every_steps *= 2
            keep = [i for i, k in enumerate(self._steps) if k % self.every_steps == 0]
            self.frames = [self.frames[i] for i in keep]
            self.labels = [self.labels[i] for i in keep]
            self._steps = [self._steps[i] for i in keep]

    @property
    def fps(self) -> float:
        """Frames per second that play the recording in real time."""
        return 1.0 / (self.every_steps * self.time_step_s)

    def labelled_frames(self) -> NDArray[np.uint8]:
        """The frames with their labels drawn on, stacked: (n, height, width, 3)."""
        from tamp_cli.execution.annotate import label_frame

        return np.stack([label_frame(f, t) if t else f for f, t in zip(self.frames, self.labels, strict=True)])

    def write(self, path: Path | str) -> Path:
        """Write the labelled frames as ``.gif`` or ``.mp4`` (needs imageio-ffmpeg), atomically."""
        import imageio.v3 as iio

        path = Path(path)
        if not self.frames:
            raise OutputError(f"{path}: nothing was recorded")
        suffix = path.suffix.lower()
        if suffix not in (".gif", ".mp4"):
            raise InputError(f"{path}: unsupported animation format {suffix!r}; valid: .gif, .mp4")
        check_record_format(suffix[1:])
        frames = self.labelled_frames()
        if suffix == ".gif":
            duration_ms = 1000.0 / self.fps
            return write_with(
                path, lambda tmp: iio.imwrite(tmp, frames, extension=".gif", duration=duration_ms, loop=0)
            )
        return write_with(path, lambda tmp: iio.imwrite(tmp, frames, extension=".mp4", fps=self.fps))
