# Type stubs of the skelmorph package (docs/python.md). Arrays: numpy float arrays of shape
# (n, 3), one point (x, y, z) per row, any float dtype, C or Fortran order.
from typing import Callable, Dict, List, Optional, Sequence, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

ArrayLike = Union[npt.NDArray[np.floating], Sequence[Sequence[float]]]
Field = Union[float, npt.NDArray[np.floating]]  # a number, or (k, 2) rows of (u, value)
Times = Union[float, npt.NDArray[np.floating]]  # a time in [0, 1] or a 1-D array of them

__version__: str

class InputError(ValueError): ...
class OutputError(OSError): ...

class Mesh:
    @property
    def vertices(self) -> npt.NDArray[np.float64]: ...  # (V, 3), read-only view
    @property
    def faces(self) -> npt.NDArray[np.int32]: ...  # (F, 3), counter-clockwise from outside
    @property
    def normals(self) -> npt.NDArray[np.float32]: ...  # (V, 3), unit, outward
    @property
    def uv(self) -> npt.NDArray[np.float32]: ...  # (V, 2), or (0, 2) without UVs
    def volume(self) -> float: ...
    def area(self) -> float: ...

class Blender:
    points: int  # the point count of every in-between
    closed: bool  # the keys blend as loops
    def __init__(self, key0: ArrayLike, key1: ArrayLike, *, method: str = "q",
                 frame: str = "rpaf", roll: str = "frenet", twist_mode: str = "separate",
                 samples: Optional[int] = None, closed: Optional[bool] = None,
                 twist: Optional[Field] = None) -> None: ...
    # (m, 3) points at a time, (T, m, 3) at an array of times; with return_frames, also the
    # (m - 1, 3, 3) (or (T, m - 1, 3, 3)) frames, columns T, N, B.
    def evaluate(self, t: Times, *, return_frames: bool = False
                 ) -> Union[npt.NDArray[np.float64],
                            Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]]: ...

class Mixer:
    points: int  # the point count of every mix
    keys: int  # K
    def __init__(self, keys: Sequence[ArrayLike], *, method: str = "q", frame: str = "rpaf",
                 roll: str = "frenet", twist_mode: str = "separate",
                 samples: Optional[int] = None,
                 twists: Optional[Sequence[Optional[Field]]] = None) -> None: ...
    # weights: K numbers summing to 1 -> (m, 3); a (T, K) array -> (T, m, 3); K fields (numbers
    # or (k, 2) rows of (u, weight)) summing to 1 along u -> (m, 3) (masks).
    def evaluate(self, weights: Union[Sequence[Field], npt.NDArray[np.floating]], *,
                 return_frames: bool = False, interp: str = "linear"
                 ) -> Union[npt.NDArray[np.float64],
                            Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]]: ...

def blend_weighted(keys: Sequence[ArrayLike],
                   weights: Union[Sequence[Field], npt.NDArray[np.floating]], *,
                   method: str = "q", frame: str = "rpaf", roll: str = "frenet",
                   twist_mode: str = "separate", samples: Optional[int] = None,
                   twists: Optional[Sequence[Optional[Field]]] = None, interp: str = "linear",
                   return_frames: bool = False
                   ) -> Union[npt.NDArray[np.float64],
                              Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]]: ...

def blend(key0: ArrayLike, key1: ArrayLike, t: Times, *, method: str = "q",
          frame: str = "rpaf", roll: str = "frenet", twist_mode: str = "separate",
          samples: Optional[int] = None, closed: Optional[bool] = None,
          twist: Optional[Field] = None, return_frames: bool = False
          ) -> Union[npt.NDArray[np.float64],
                     Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]]: ...

def tube(curve: ArrayLike, radius: Field, *, sides: int = 16, caps: str = "flat",
         profile: Union[None, str, npt.NDArray[np.floating]] = None, cap_rings: int = 8,
         uv: str = "world", limit_radius: bool = False,
         closed: Optional[bool] = None) -> Mesh: ...

def convolve(curves: Union[ArrayLike, Sequence[ArrayLike]], radius: Field, voxel: float, *,
             lambda_: float = 1.2, adaptivity: float = 0.0, vdb: Optional[str] = None,
             velocity: str = "velocity", frame: int = 0,
             max_voxels: float = 400000000.0) -> Mesh: ...

class Frame:
    frame: Union[int, float]  # the frame asked for (an int when whole)
    curves: Dict[str, npt.NDArray[np.float64]]  # skeleton name -> (n, 3)
    # skeleton name -> (n - 1, 3, 3): one rotation an edge, columns T, N, B,
    # as Blender.evaluate(return_frames=True) gives them
    curve_frames: Dict[str, npt.NDArray[np.float64]]
    # [[deform]] name -> {"positions": (V, 3), "normals": (K, 3)}, Z-up; normals (0, 3) when
    # the mesh has none; on the rest key's frame the input mesh's own values bit for bit
    deforms: Dict[str, Dict[str, npt.NDArray[np.float64]]]
    tubes: Dict[str, Mesh]
    convolution_meshes: Dict[str, Mesh]
    tight_tubes: List[str]

class Scene:
    @staticmethod
    def load(path: str) -> "Scene": ...
    @staticmethod
    def from_toml(text: str, name: str = "<string>", base_dir: str = ".") -> "Scene": ...
    @staticmethod
    def demo() -> "Scene": ...
    @property
    def path(self) -> str: ...
    @property
    def first(self) -> int: ...
    @property
    def last(self) -> int: ...
    @property
    def fps(self) -> float: ...
    @property
    def folder(self) -> str: ...
    @property
    def up_axis(self) -> str: ...  # "z" or "y"
    @property
    def skeletons(self) -> List[str]: ...
    @property
    def tubes(self) -> List[str]: ...
    @property
    def convolutions(self) -> List[str]: ...
    def frame(self, frame: float) -> Frame: ...  # whole or fractional (sub-frames)
    # frames: a frame, a range, or (first, last[, step]); chunk: (index, count).
    def run(self, out: Optional[str] = None, *, threads: Optional[int] = None,
            chunk: Optional[Tuple[int, int]] = None,
            frames: Union[None, int, range, Tuple[int, int], Tuple[int, int, int]] = None,
            skip_existing: bool = False,
            progress: Optional[Callable[[int, int, int], None]] = None,
            memory: Optional[float] = None) -> Dict[str, object]: ...
    def contacts(self) -> List[str]: ...
    # A new Scene: key key_index of the skeleton given (n, 3) points, checked as a scene
    # file's key points; the rest shared, and only that skeleton prepared again.
    def with_key_points(self, skeleton: str, key_index: int, points: ArrayLike) -> "Scene": ...

# The names of a run's files (python/src/bind_files.cpp), as the writers give them.
def frame_path(folder: str, name: str, frame: int, ext: str) -> str: ...  # NAME.-0003.EXT
def is_closed(points: ArrayLike) -> bool: ...  # the first point repeated at the end

class SceneFiles:  # what scene_files returns (a types.SimpleNamespace)
    path: str
    out: str
    first: int
    last: int
    velocity: str  # [output] velocity, the .vdb files' vec3s grid
    # dicts of kind ("tube" or "deform"), name, tube (the name; None for a deform), format
    # ("pc2" or "mdd"), path, mesh and object (a deform's mesh file and OBJ object; else None)
    caches: List[Dict[str, Optional[str]]]
    # dicts of kind ("curve", "tube", "vdb", ...), name, ext, path, in the order written
    def frame(self, frame: int) -> List[Dict[str, str]]: ...

def scene_files(path: str, out: str) -> SceneFiles: ...  # the scene read as Scene.load
class PointCache:  # what read_point_cache returns (a types.SimpleNamespace)
    samples: npt.NDArray[np.float32]  # (S, n, 3), one sample a frame
    first: int  # the first sample's frame
    fps: float

def read_point_cache(path: str) -> PointCache: ...  # .pc2 or .mdd, by extension
def write_point_cache(path: str, samples: npt.NDArray[np.floating], *, first: int = 1,
                      fps: float = 24.0) -> None: ...  # atomic; .pc2 or .mdd, by extension
def read_curve(path: str, object: Optional[str] = None) -> npt.NDArray[np.float64]: ...  # .xyz/.obj
def write_curve(path: str, points: ArrayLike) -> None: ...  # .xyz or .obj, atomic

class MeshFile:  # what read_mesh returns (a types.SimpleNamespace)
    vertices: npt.NDArray[np.float64]  # (V, 3)
    face_offsets: npt.NDArray[np.int64]  # (F + 1,)
    face_vertices: npt.NDArray[np.int32]  # face f: face_vertices[face_offsets[f]:face_offsets[f + 1]]
    uv: Optional[npt.NDArray[np.float64]]  # (C, 2) the corners', when every corner has one

def read_mesh(path: str, object: Optional[str] = None) -> MeshFile: ...  # .obj, .ply or .off
# key (method, frame, roll, interpolation, twist_mode, self_intersection, profile, caps, uv)
# -> {"names": (name, ...), "default": name}
def option_names() -> Dict[str, Dict[str, object]]: ...
# A mesh's vertices bound to a rest curve (docs/deform.md). rest_frames / frames: the curve's
# (n - 1, 3, 3) frames (columns T, N, B, as Blender.evaluate(return_frames=True) gives them);
# None frames a curve by its own shape. weights: (V,) in [0, 1]. zone, falloff: world units.
class AxialBinding:
    vertices: int  # V
    points: int  # n, the rest's point count every curve must have
    closed: bool  # the rest is a closed loop
    has_normals: bool
    # counts (vertices, before_start, after_end, off_plane, still, partial, ambiguous, folded),
    # ambiguous_first / folded_first: (vertex, arc, distance, other) tuples, max_distance
    summary: Dict[str, object]
    def __init__(self, vertices: ArrayLike, rest: ArrayLike, *,
                 rest_frames: Optional[npt.NDArray[np.floating]] = None,
                 normals: Optional[ArrayLike] = None,
                 weights: Optional[npt.NDArray[np.floating]] = None, zone: float = ...,
                 falloff: float = 0.0, ambiguity: float = 1e-6) -> None: ...
    # (V, 3) float64 positions; (positions, normals) when normals were bound; the uint32
    # indices of the vertices that fold on this curve last with return_folds=True. out: a
    # kept C-contiguous (V, 3) float64 or float32 array written and returned in place of the
    # positions (float32: the float64 positions rounded; beyond float32: InputError, out
    # unchanged): no positions allocated per frame (normals, when bound: a new array a call).
    def deform(self, curve: ArrayLike, *, frames: Optional[npt.NDArray[np.floating]] = None,
               scale: Optional[npt.NDArray[np.floating]] = None, return_folds: bool = False,
               out: Optional[npt.NDArray[np.floating]] = None
               ) -> Union[npt.NDArray[np.floating], Tuple[npt.NDArray, ...]]: ...
    # (T, n, 3) curves (and (T, n - 1, 3, 3) frames): (T, V, 3) positions (and normals).
    def deform_many(self, curves: npt.NDArray[np.floating], *,
                    frames: Optional[npt.NDArray[np.floating]] = None,
                    scale: Optional[npt.NDArray[np.floating]] = None
                    ) -> Union[npt.NDArray[np.float64],
                               Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]]: ...
    # edge, u, arc (world units from point 0), weight, end (bound rigidly to an end frame)
    def place(self, vertex: int) -> Dict[str, object]: ...

# tube of one curve after another into buffers kept between builds (python/src/bind_live.cpp):
# each build's arrays are tube(curve, radius, **options)'s, bit for bit. The arrays are
# read-only views of the builder's buffers: a build of the same size writes its values into
# them; after a build of another size the views taken before keep the old values (and memory).
# ValueError reading them before the first build or after a failed one.
class TubeBuilder:
    def __init__(self, radius: Field, *, sides: int = 16, caps: str = "flat",
                 profile: Union[None, str, npt.NDArray[np.floating]] = None, cap_rings: int = 8,
                 uv: str = "world", limit_radius: bool = False,
                 closed: Optional[bool] = None, rotation: float = 0.0,
                 positions_only: bool = False) -> None: ...
    # positions_only: vertices and faces alone (normals and uv then raise ValueError).
    # True when the faces were written (the first build, after a failed one, another point
    # count, closed or not); False: only the vertices changed. The GIL is released.
    # frames: the curve's own (n - 1, 3, 3) edge frames (Scene.frame's curve_frames); None: RPAF.
    def build(self, curve: ArrayLike, *, frames: Optional[ArrayLike] = None) -> bool: ...
    @property
    def vertices(self) -> npt.NDArray[np.float64]: ...  # (V, 3)
    @property
    def vertices32(self) -> npt.NDArray[np.float32]: ...  # (V, 3), vertices rounded to float
    @property
    def normals(self) -> npt.NDArray[np.float32]: ...  # (V, 3), unit, outward
    @property
    def faces(self) -> npt.NDArray[np.int32]: ...  # (F, 3), counter-clockwise from outside
    @property
    def uv(self) -> npt.NDArray[np.float32]: ...  # (V, 2)
    @property
    def topology_changed(self) -> bool: ...  # what the last build returned
    @property
    def uv_changed(self) -> bool: ...  # the last build's uv differ in a bit, or faces changed
