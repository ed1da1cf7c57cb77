"""Headless camera frames of the grasp (TinyRenderer), saved as PNG with matplotlib."""
import numpy as np
import pybullet as p


def save_camera_png(c: int, gripping_point_w: np.ndarray, task_axes_w: np.ndarray, path: str,
                    width: int = 640, height: int = 480) -> None:
    """Save a frame looking at the grasp from the side of the task plane.

    ``task_axes_w``: columns x̂, ŷ, ẑ of the task frame (world).
    """
    import matplotlib.image
    T = task_axes_w
    target = gripping_point_w - 0.06 * T[:, 1]
    eye = target - 0.55 * T[:, 2] + 0.1 * T[:, 1]
    view = p.computeViewMatrix(list(eye), list(target), list(T[:, 1]), physicsClientId=c)
    proj = p.computeProjectionMatrixFOV(50, width / height, 0.05, 5.0, physicsClientId=c)
    img = p.getCameraImage(width, height, view, proj, renderer=p.ER_TINY_RENDERER,
                           physicsClientId=c)
    rgb = np.reshape(np.array(img[2], dtype=np.uint8), (height, width, 4))[:, :, :3]
    matplotlib.image.imsave(path, rgb, format="png")
