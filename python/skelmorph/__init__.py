"""skelmorph: skeleton curve blending (Lazarus 1995), tubes and convolution surfaces.

Arrays in are (n, 3) arrays of any float dtype (float16 to longdouble), C or Fortran order,
one point per row (x, y, z); anything else is refused with an InputError naming the argument.
Arrays out are numpy arrays: points float64 (n, 3), frames float64 (n - 1, 3, 3) (columns
T, N, B of each edge's frame), mesh faces int32 (F, 3), normals and uv float32. Results are
returned, never written into arguments. Long calls (tube, convolve, Scene.run, Scene.frame)
release the GIL and stop on Ctrl-C (KeyboardInterrupt) within a fraction of a second,
leaving no file. See docs/python.md.
"""

from typing import Optional, Sequence, Union

import numpy as np

from . import _skelmorph
from ._skelmorph import AxialBinding, Frame, InputError, Mesh, OutputError, Scene
from ._skelmorph import (frame_path, is_closed, option_names, read_curve, read_mesh,  # noqa: F401
                         read_point_cache, scene_files, write_curve, write_point_cache)  # bind_files.cpp

__all__ = [
    "AxialBinding", "Blender", "Frame", "InputError", "Mesh", "Mixer", "OutputError", "Scene",
    "blend", "blend_weighted", "convolve", "tube",
]
__version__ = "0.1.0"

ArrayLike = Union[np.ndarray, Sequence[Sequence[float]]]
Field = Union[float, ArrayLike]


class Blender(_skelmorph.Blender):
    """Two key curves encoded once (the paper's intrinsic form), evaluated at any time.

    Blender(key0, key1, *, method="q", frame="rpaf", roll="frenet", twist_mode="separate",
            samples=None, closed=None, twist=None)

    key0, key1: (n, 3) float arrays, the curves at t = 0 and t = 1. They need the same point
        count unless `samples` resamples both by arc length to that many points.
    method: "q" (slerp of the frame progressions: linear angular velocity) or "a" (lerp of
        the turning and binormal angles: curvature and torsion).
    frame: "rpaf" (rotation-minimising) or "frenet", the adapted frame of both keys.
    roll: "frenet" (both keys start with the Frenet frame at their first bend, the paper) or
        "minimal" (the second key rolled to minimise the deformation).
    twist_mode: "separate" (twist apart, geometry unchanged) or "global".
    closed: None blends loops when both keys are closed (last point equal to the first);
        True requires it; False blends them as open curves.
    twist: a twist (radians) of the second key's frames about the tangent: a number or a
        (k, 2) array of (normalised arc length, angle) rows.

    The numbers are those of `skelmorph blend` for the same keys and options, bit for bit.
    """

    def evaluate(self, t, *, return_frames: bool = False):
        """The in-between at time t in [0, 1]: an (m, 3) float64 array of points.

        t may be a 1-D array of times: a (T, m, 3) stack. With return_frames=True, a tuple
        (points, frames), frames (m - 1, 3, 3) (or (T, m - 1, 3, 3)) rotation matrices whose
        columns are the tangent, normal and binormal of each edge.
        """
        return super().evaluate(t, return_frames=return_frames)


def blend(key0: ArrayLike, key1: ArrayLike, t, *, method: str = "q", frame: str = "rpaf",
          roll: str = "frenet", twist_mode: str = "separate", samples: Optional[int] = None,
          closed: Optional[bool] = None, twist: Optional[Field] = None,
          return_frames: bool = False):
    """The in-between of two key curves at time t (see Blender for the options).

    Returns an (m, 3) float64 array (a (T, m, 3) stack when t is a 1-D array), and the
    frames too with return_frames=True. Equal to `skelmorph blend KEY0 KEY1 --t T` to the
    last bit.
    """
    return Blender(key0, key1, method=method, frame=frame, roll=roll, twist_mode=twist_mode,
                   samples=samples, closed=closed, twist=twist).evaluate(
                       t, return_frames=return_frames)


class Mixer(_skelmorph.Mixer):
    """K >= 1 key curves encoded once, mixed by weights in intrinsic space (blend shapes).

    Mixer(keys, *, method="q", frame="rpaf", roll="frenet", twist_mode="separate",
          samples=None, twists=None)

    keys: a sequence of K (n, 3) float arrays of one point count (or any counts with
        `samples`, which resamples each by arc length), all open or all closed (last point =
        first): loops mix as loops, closed with the least change (docs/blend-shapes.md).
    Edge lengths and method A's angles are mixed as weighted sums, method Q's frame
    progressions and the first frame as a weighted geodesic mean about the keys' Karcher
    mean: two keys with weights (1 - t, t) give Blender(...).evaluate(t) within 1e-12 of
    the length. roll="minimal" rolls every key to the first key's frames.
    twists: None, or K entries (None or a twist field as in Blender) for each key's frames.
    See docs/blend-shapes.md.
    """

    def evaluate(self, weights, *, return_frames: bool = False, interp: str = "linear"):
        """The mix: an (m, 3) float64 array of points.

        weights: K numbers summing to 1 (a weight may be negative or above 1: extrapolation;
            refused where an edge would not stay positive), or a (T, K) array (a (T, m, 3)
            stack back), or K entries of which some are (k, 2) arrays of (u, weight) rows:
            masks, weights varying along the first key's normalised arc length u (with
            interp "linear" or "smooth"), summing to 1 at every u.
        With return_frames=True, (points, frames) as Blender.evaluate.
        """
        return super().evaluate(weights, return_frames=return_frames, interp=interp)


def blend_weighted(keys, weights, *, method: str = "q", frame: str = "rpaf",
                   roll: str = "frenet", twist_mode: str = "separate",
                   samples: Optional[int] = None, twists=None, interp: str = "linear",
                   return_frames: bool = False):
    """K key curves mixed by weights (see Mixer): the same numbers as
    `skelmorph blend K0 K1 ... --weights w0,w1,...`, to the last bit."""
    return Mixer(keys, method=method, frame=frame, roll=roll, twist_mode=twist_mode,
                 samples=samples, twists=twists).evaluate(
                     weights, return_frames=return_frames, interp=interp)


def tube(curve: ArrayLike, radius: Field, *, sides: int = 16, caps: str = "flat",
         profile=None, cap_rings: int = 8, uv: str = "world", limit_radius: bool = False,
         closed: Optional[bool] = None) -> Mesh:
    """A generalized cylinder swept along `curve` (an (n, 3) float array), as `skelmorph tube`.

    radius: world units, a number or a (k, 2) array of (normalised arc length, radius) rows.
    sides: sides of the circle profile. profile: None (circle), "circle", "square", the path
        of a profile file ('y z' lines), or a (k, 2) array of a closed polygon.
    caps: "flat", "round" or "none". uv: "world" or "normalized" texture units.
    closed: None makes a closed curve (last point = first) a tube closed on itself.
    Returns a Mesh (vertices, faces, normals, uv as numpy arrays).
    """
    return _skelmorph.tube(curve, radius, sides=sides, caps=caps, profile=profile,
                           cap_rings=cap_rings, uv=uv, limit_radius=limit_radius, closed=closed)


def convolve(curves, radius: Field, voxel: float, *, lambda_: float = 1.2,
             adaptivity: float = 0.0, vdb: Optional[str] = None, velocity: str = "velocity",
             frame: int = 0) -> Mesh:
    """The convolution surface of one or more curves, meshed, as `skelmorph convolve`.

    curves: an (n, 3) float array or a sequence of them; they blend into one surface.
    radius: the surface's radius around each curve (world units, a number or a field).
    voxel: voxel size (world units). lambda_: kernel support over radius (> 1).
    vdb: if given (a path ending in .vdb), also writes the .vdb file (grids 'surface',
        'density' and a zero velocity grid named `velocity`: letters, digits and '_', not
        'surface' or 'density') exactly as `skelmorph convolve -o VDB` does, once the mesh
        is made. adaptivity: in [0, 1].
    Returns the level set's Mesh.
    """
    return _skelmorph.convolve(curves, radius, voxel, lambda_=lambda_, adaptivity=adaptivity,
                               vdb=vdb, velocity=velocity, frame=frame)
