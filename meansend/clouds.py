"""Point-cloud files in and out (PLY, PCD, .npy) and the checks a cloud must pass before
features are computed from it.

PLY is read and written by trimesh, PCD by pypcd4, `.npy` by NumPy: any (N, 3) float array,
metres. Clouds are written as float32, as `segment` stores them, so a pipeline scene read
back is bit for bit the cloud that `featurize` saw.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from meansend.artifacts import atomic_path
from meansend.errors import MeansendError

SUFFIXES = (".ply", ".pcd", ".npy")
# A cloud wider than this is not a tabletop object in metres: most likely millimetres.
MAX_EXTENT = 10.0
# How far outside the workspace (the half disc x >= 0 on the table) a point may lie, in
# metres: an object's points extend past its centre, and the tall ones rise above the table.
WORKSPACE_MARGIN = 0.25
Z_RANGE = (-0.25, 1.5)


class CloudError(MeansendError):
    """A point-cloud or capture file that cannot be read or used; the message names it."""


def missing_file(path: Path) -> str:
    """Why `path`, which is no regular file, cannot be read: a folder, or nothing there."""
    return "a folder, not a file" if path.is_dir() else "no such file"


def read_cloud(path: str | Path) -> np.ndarray:
    """The points (N, 3) float64 of a PLY, PCD or .npy file (unchecked beyond the shape)."""
    path = Path(path)
    if path.suffix.lower() not in SUFFIXES:
        raise CloudError(f"{path}: unknown point-cloud format {path.suffix!r} "
                         f"(known: {', '.join(SUFFIXES)})")
    if not path.is_file():
        raise CloudError(f"{path}: {missing_file(path)}")
    try:
        points = _READERS[path.suffix.lower()](path)
    except CloudError:
        raise
    except Exception as exc:  # each library has its own errors for a damaged file
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise CloudError(f"{path}: not a readable {path.suffix[1:].upper()} point cloud "
                         f"({reason[:80]})") from None
    points = np.asarray(points)
    # kinds i, u, f: integers and floats; complex, bool, strings, dates and records are refused
    if points.ndim != 2 or points.shape[1] != 3 or points.dtype.kind not in "iuf":
        raise CloudError(f"{path}: expected (N, 3) real numbers, got shape {points.shape} "
                         f"of {points.dtype}")
    if len(points) == 0:
        raise CloudError(f"{path}: no points")
    return points.astype(np.float64)


def _read_ply(path: Path) -> np.ndarray:
    import trimesh

    geometry = trimesh.load(path, file_type="ply", process=False)
    vertices = getattr(geometry, "vertices", None)
    if vertices is None:
        raise CloudError(f"{path}: a PLY file without vertices")
    vertices = np.asarray(vertices)
    # trimesh reads an ASCII body's rows as they come, so a cut or padded file reads as fewer
    # or more points than its header declares: the header's counts are checked here
    fmt, elements, rows = _ply_layout(path)
    if elements.get("vertex", len(vertices)) != len(vertices):
        raise CloudError(f"{path}: the header declares {elements['vertex']} vertices, the file "
                         f"holds {len(vertices)} (cut short?)")
    if fmt == "ascii" and rows != sum(elements.values()):
        raise CloudError(f"{path}: the header declares {sum(elements.values())} rows of data, "
                         f"the file holds {rows}")
    return vertices


def _ply_layout(path: Path) -> tuple[str, dict[str, int], int]:
    """A PLY file's format, element counts (name -> count) and, for ASCII, its data rows."""
    data = path.read_bytes()
    end = data.find(b"end_header")
    header = data[:end].decode("ascii", errors="replace").splitlines() if end >= 0 else []
    fmt, elements = "", {}
    for line in header:
        words = line.split()
        if len(words) >= 2 and words[0] == "format":
            fmt = words[1]
        elif len(words) == 3 and words[0] == "element" and words[2].isdigit():
            elements[words[1]] = int(words[2])
    body = data[end:].split(b"\n", 1)[1] if end >= 0 and b"\n" in data[end:] else b""
    rows = sum(1 for line in body.splitlines() if line.strip()) if fmt == "ascii" else 0
    return fmt, elements, rows


def _read_pcd(path: Path) -> np.ndarray:
    from pypcd4 import PointCloud

    cloud = PointCloud.from_path(path)
    missing = [f for f in "xyz" if f not in cloud.fields]
    if missing:
        raise CloudError(f"{path}: a PCD file without the field {missing[0]!r}")
    points = cloud.numpy(("x", "y", "z"))
    # an ASCII body is read row by row: a cut or padded file holds another count than POINTS
    if len(points) != cloud.metadata.points:
        raise CloudError(f"{path}: the header declares POINTS {cloud.metadata.points}, the "
                         f"file holds {len(points)}")
    return points


def _read_npy(path: Path) -> np.ndarray:
    return np.load(path, allow_pickle=False)


_READERS = {".ply": _read_ply, ".pcd": _read_pcd, ".npy": _read_npy}


def write_cloud(path: str | Path, points: np.ndarray) -> None:
    """Write (N, 3) points as float32 to a PLY, PCD or .npy file (by suffix), atomically."""
    path = Path(path)
    points = np.ascontiguousarray(points, dtype=np.float32)
    with atomic_path(path) as tmp:
        if path.suffix == ".ply":
            import trimesh

            tmp.write_bytes(trimesh.PointCloud(points).export(file_type="ply"))
        elif path.suffix == ".pcd":
            from pypcd4 import PointCloud

            PointCloud.from_xyz_points(points).save(tmp)
        elif path.suffix == ".npy":
            with open(tmp, "wb") as f:
                np.save(f, points)
        else:
            raise CloudError(f"{path}: unknown point-cloud format {path.suffix!r}")


def check_cloud(points: np.ndarray, source: str, workspace_radius: float,
                min_points: int = 1) -> np.ndarray:
    """`points` (N, 3) if at least `min_points` (segment's `min_points`: the pipeline drops an
    object with fewer), finite, in metres and in the robot's workspace; else CloudError.

    The workspace is the half disc x >= 0 of `workspace_radius` about the robot's base on
    the table (z = 0), widened by WORKSPACE_MARGIN, with z in Z_RANGE.
    """
    if len(points) < min_points:
        raise CloudError(f"{source}: {len(points)} points, fewer than segment.min_points = "
                         f"{min_points} (the pipeline drops such an object)")
    bad = int(np.count_nonzero(~np.isfinite(points).all(axis=1)))
    if bad:
        raise CloudError(f"{source}: {bad} of {len(points)} points are NaN or infinite")
    extent = float((points.max(axis=0) - points.min(axis=0)).max())
    if extent > MAX_EXTENT:
        raise CloudError(f"{source}: the cloud spans {extent:.4g} (over {MAX_EXTENT:g} m): "
                         "millimetres? clouds must be in metres")
    radius = np.hypot(points[:, 0], points[:, 1])
    outside = ((points[:, 0] < -WORKSPACE_MARGIN) | (radius > workspace_radius + WORKSPACE_MARGIN)
               | (points[:, 2] < Z_RANGE[0]) | (points[:, 2] > Z_RANGE[1]))
    if outside.any():
        centre = points.mean(axis=0)
        raise CloudError(f"{source}: {int(outside.sum())} of {len(points)} points lie outside "
                         f"the robot's workspace (half disc x >= 0, radius {workspace_radius:g} m, "
                         f"z in {Z_RANGE[0]:g}..{Z_RANGE[1]:g} m); centroid "
                         f"({centre[0]:.3f}, {centre[1]:.3f}, {centre[2]:.3f}) m. Robot frame? "
                         "(give --pose for a camera-frame cloud)")
    return points
