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

# The bindings (python/src/bind_*.cpp) hold the defaults and the docstrings; this layer adds
# only the one-call forms blend and blend_weighted.
from ._skelmorph import AxialBinding, Blender, Frame, InputError, Mesh, Mixer, OutputError, Scene
from ._skelmorph import convolve, tube
from ._skelmorph import (frame_path, is_closed, option_names, read_curve, read_mesh,  # noqa: F401
                         read_point_cache, scene_files, write_curve, write_point_cache)  # bind_files.cpp
from ._skelmorph import TubeBuilder  # bind_live.cpp

__all__ = [
    "AxialBinding", "Blender", "Frame", "InputError", "Mesh", "Mixer", "OutputError", "Scene",
    "blend", "blend_weighted", "convolve", "tube", "TubeBuilder",
]
__version__ = "0.1.0"

ArrayLike = Union[np.ndarray, Sequence[Sequence[float]]]
Field = Union[float, ArrayLike]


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


def blend_weighted(keys, weights, *, method: str = "q", frame: str = "rpaf",
                   roll: str = "frenet", twist_mode: str = "separate",
                   samples: Optional[int] = None, twists=None, interp: str = "linear",
                   return_frames: bool = False):
    """K key curves mixed by weights (see Mixer): the same numbers as
    `skelmorph blend K0 K1 ... --weights w0,w1,...`, to the last bit."""
    return Mixer(keys, method=method, frame=frame, roll=roll, twist_mode=twist_mode,
                 samples=samples, twists=twists).evaluate(
                     weights, return_frames=return_frames, interp=interp)
